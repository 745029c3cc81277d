#include "solver_log.h"

#include <glog/logging.h>

#include <cstdlib>
#include <string_view>

namespace identune::cli {

void RouteSolverLog(bool verbose) {
  const char* environment = std::getenv("IDENTUNE_LOG");
  const bool on = verbose || (environment != nullptr && std::string_view(environment) != "" &&
                              std::string_view(environment) != "0");
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = on ? google::GLOG_INFO : google::GLOG_FATAL;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("identune");
}

}  // namespace identune::cli
