// identune.Recording: one recording (ident::IoData) and the name it is known by (its file,
// as given to identune.read, or "<array>" for one made from arrays). Shared, immutable:
// the NumPy arrays t, u, y are read-only views of the IoData's vectors.
#pragma once

#include <memory>
#include <string>

#include "identune/ident/io_data.h"

namespace identune::python {

struct PyRecording {
  std::shared_ptr<const ident::IoData> data;
  std::string name;
};

}  // namespace identune::python
