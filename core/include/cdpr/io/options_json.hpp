// Reading a registry entry's options from JSON: keys checked against the schema, each value
// checked against its kind, defaults filled in, paths resolved against the referring file.
#pragma once

#include <string>
#include <vector>

#include "cdpr/io/json_view.hpp"
#include "cdpr/registry/options.hpp"

namespace cdpr {

/// Reads every option of `schema` present in the object `v` (and the defaults of the absent
/// ones). Keys not in the schema and not in `also_allowed` are errors; so is a missing
/// required option. Path options not absolute are resolved against `base_dir`.
OptionValues read_options(const JsonView& v, const OptionSchema& schema,
                          const std::vector<std::string>& also_allowed,
                          const std::string& base_dir = "");

/// The value of the field `key` of the object `v` (present) as an option of that kind; throws
/// ConfigError "file: path.key: expected ..., got ..." if it is not one.
OptionValue read_option(const JsonView& v, const std::string& key, OptionKind kind,
                        const std::string& base_dir = "");

/// Runs `make()` and turns an OptionError it throws into "file: path.option: message".
template <class F>
auto with_option_errors(const JsonView& v, F&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const OptionError& e) {
    v.fail_field(e.option(), e.message());
  }
}

}  // namespace cdpr
