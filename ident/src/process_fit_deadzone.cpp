// The dead-zone structures' fits, compiled apart from the linear ones (fit_structure.h).
#include <vector>

#include "fit_structure.h"
#include "model_structures.h"

namespace identune::ident::fitting {

ProcessFit FitBehindDeadZone(const std::vector<IoData>& experiments,
                             const ProcessFitOptions& options, const FitRequest& request,
                             bool symmetric) {
  return structures::WithStructure<ProcessFit>(options.structure, [&](auto linear) -> ProcessFit {
    using S = decltype(linear);
    if (symmetric) {
      return FitStructure<structures::WithDeadZone<S, true>>(experiments, options, request);
    } else {
      return FitStructure<structures::WithDeadZone<S, false>>(experiments, options, request);
    }
  });
}

}  // namespace identune::ident::fitting
