// A setting of a workflow step that its rules refuse, named by its field as the settings
// struct spells it: "robust_loss: 'x' is not none, huber:SCALE or cauchy:SCALE". The CLI
// reports it in the terms of the flag that sets the field, Python in the keyword's (which
// is the field's name).
#pragma once

#include <string>

#include "identune/analysis/error.h"

namespace identune::workflow {

class SettingError : public InvalidInput {
 public:
  SettingError(std::string field, std::string rule)
      : InvalidInput(field + ": " + rule), field_(std::move(field)), rule_(std::move(rule)) {}
  const std::string& field() const { return field_; }  ///< e.g. "max_delay_s"
  const std::string& rule() const { return rule_; }    ///< e.g. "must be >= 0, got -1"

 private:
  std::string field_, rule_;
};

}  // namespace identune::workflow
