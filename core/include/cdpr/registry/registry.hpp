// One registry per extensible family (controllers, tension-distribution methods, cable models,
// disturbances, trajectories). An entry holds a name, a one-line description, its options
// schema and a factory; parsing, name lists, help texts and error messages all come from here.
//
// Adding a built-in method is one new source file in the family's folder, e.g.
// core/src/control/controllers/<name>.cpp, that defines its registration with
// CDPR_REGISTER_BUILTIN. The build (core/CMakeLists.txt, cdpr_builtin_family) lists the folder
// and generates the function that calls every registration, so the linker keeps each file even
// from the static library, and nothing else is edited. A program that links the library adds
// its own entries with `registry.add(...)` before it builds scenarios (see
// examples/custom_controller).
//
// Registration happens once, before any thread reads a registry: built-ins on the first call
// of the family's accessor (a function-local static, thread-safe), user entries in main().
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "cdpr/model/errors.hpp"
#include "cdpr/registry/options.hpp"

namespace cdpr {

/// What every entry has. A family's entry type derives from it and adds its factory.
struct EntryInfo {
  std::string name;         ///< the JSON / CLI name ("integrated")
  std::string description;  ///< one line
  OptionSchema options;     ///< the entry's own options (beyond the family's common ones)
  int rank = 1000;          ///< listing order: lower first, then by name (built-ins use < 100)
};

template <class Entry>
class Registry {
 public:
  /// `family` names the family in messages ("controller"); `common` are options every entry
  /// of the family accepts (e.g. the controllers' gains).
  explicit Registry(std::string family, OptionSchema common = {})
      : family_(std::move(family)), common_(std::move(common)) {}

  /// Adds an entry. Throws ConfigError on an empty or duplicate name, or an option that
  /// shadows a common one.
  void add(Entry e) {
    if (e.name.empty()) throw ConfigError(family_ + " registry: an entry needs a name");
    if (entries_.count(e.name))
      throw ConfigError(family_ + " registry: \"" + e.name + "\" is registered twice");
    for (const OptionSpec& o : e.options)
      for (const OptionSpec& c : common_)
        if (o.name == c.name)
          throw ConfigError(family_ + " registry: \"" + e.name + "\": option \"" + o.name +
                            "\" is already a common option");
    entries_.emplace(e.name, std::move(e));
  }

  const Entry* find(const std::string& name) const {
    const auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }

  /// Throws ConfigError "unknown <family> "x": expected one of "a", "b"".
  const Entry& at(const std::string& name) const {
    if (const Entry* e = find(name)) return *e;
    throw ConfigError("unknown " + family_ + " \"" + name + "\": expected one of " + choices());
  }

  /// In listing order (rank, then name).
  std::vector<const Entry*> entries() const {
    std::vector<const Entry*> out;
    for (const auto& kv : entries_) out.push_back(&kv.second);
    // entries_ is ordered by name; (rank, name) is a total order, so std::sort gives the same
    // listing as a stable sort by rank without std::stable_sort's temporary buffer.
    std::sort(out.begin(), out.end(), [](const Entry* a, const Entry* b) {
      return a->rank != b->rank ? a->rank < b->rank : a->name < b->name;
    });
    return out;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry* e : entries()) out.push_back(e->name);
    return out;
  }
  /// "\"a\", \"b\"": the list an error message offers.
  std::string choices() const {
    std::string s;
    for (const Entry* e : entries()) s += (s.empty() ? "\"" : ", \"") + e->name + "\"";
    return s;
  }
  /// Every option an entry accepts: the common ones, then its own.
  OptionSchema schema_of(const Entry& e) const {
    OptionSchema s = common_;
    s.insert(s.end(), e.options.begin(), e.options.end());
    return s;
  }
  const OptionSchema& common_options() const { return common_; }
  const std::string& family() const { return family_; }

 private:
  std::string family_;
  OptionSchema common_;
  std::map<std::string, Entry> entries_;
};

/// A family's registry with its built-ins registered: for the family's accessor, as
/// `static R r = make_builtin_registry<Entry>("family", detail::register_builtin_x); return r;`.
template <class Entry>
Registry<Entry> make_builtin_registry(std::string family,
                                      void (*register_builtins)(Registry<Entry>&),
                                      OptionSchema common = {}) {
  Registry<Entry> r(std::move(family), std::move(common));
  register_builtins(r);
  return r;
}

/// A help text for a whole family: each entry with its description and options.
std::string describe_options(const OptionSchema& schema, const std::string& indent);
template <class Entry>
std::string registry_help(const Registry<Entry>& r) {
  std::string s;
  if (!r.common_options().empty())
    s += "common options of every " + r.family() + ":\n" +
         describe_options(r.common_options(), "    ");
  for (const Entry* e : r.entries()) {
    s += "  " + e->name + std::string(e->name.size() < 22 ? 22 - e->name.size() : 1, ' ') +
         e->description + "\n";
    s += describe_options(e->options, "      ");
  }
  return s;
}

}  // namespace cdpr

#define CDPR_BUILTIN_CAT2_(a, b) a##b
#define CDPR_BUILTIN_CAT_(a, b) CDPR_BUILTIN_CAT2_(a, b)
/// In a built-in entry's file: `CDPR_REGISTER_BUILTIN(cdpr::ControllerRegistry, r) { r.add(...);
/// }`. The build defines CDPR_BUILTIN_ID (<family>_<file stem>) for each file of a family folder.
#define CDPR_REGISTER_BUILTIN(RegistryType, param) \
  void CDPR_BUILTIN_CAT_(cdpr_builtin_, CDPR_BUILTIN_ID)(RegistryType & param)
