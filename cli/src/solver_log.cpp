#include "solver_log.h"

#include <glog/logging.h>

#include <cstdlib>
#include <string_view>

namespace identune::cli {

void RouteSolverLog(bool verbose) {
  const char* environment = std::getenv("IDENTUNE_LOG");
  const std::string_view asked = environment != nullptr ? environment : "";
  const bool on = verbose || (!asked.empty() && asked != "0");
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = on ? google::GLOG_INFO : google::GLOG_FATAL;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("identune");
}

}  // namespace identune::cli
