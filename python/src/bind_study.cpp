// Studies: load a spec and run it with the GIL released; python/cdpr/study.py reads the tables.
#include <string>

#include "cdpr/model/errors.hpp"
#include "cdpr/studies/study.hpp"
#include "common.hpp"

namespace cdpr::python {

namespace {

// A dict spec is written to a temporary file by study.py; errors and records name `label`
// (e.g. "<dict>") instead of that file.
std::string relabel(std::string text, const std::string& path, const std::string& label) {
  if (label.empty()) return text;
  for (std::size_t at = text.find(path); at != std::string::npos; at = text.find(path, at))
    text.replace(at, path.size(), label), at += label.size();
  return text;
}

}  // namespace

void bind_study(py::module_& m) {
  m.def(
      "_run_study",
      [](const std::string& path, const std::string& label, const std::string& out, int threads,
         bool fresh, bool progress) {
        if (threads < 0) throw std::invalid_argument("threads: expected an integer >= 0");
        study::Spec spec;
        try {
          spec = study::load_spec(path);
        } catch (const ConfigError& e) {
          throw ConfigError(relabel(e.what(), path, label));
        }
        if (!label.empty()) spec.file = label;
        study::RunnerOptions o;
        o.out_dir = out.empty() ? cdpr::study::default_out_dir(spec.name) : out;
        o.threads = threads;
        o.fresh = fresh;
        o.progress = progress;
        int code = 0;
        {
          py::gil_scoped_release nogil;
          code = study::run_study(spec, o);
        }
        return py::make_tuple(code, o.out_dir, spec.name, spec.runs.size());
      },
      py::arg("path"), py::arg("label"), py::arg("out"), py::arg("threads"), py::arg("fresh"),
      py::arg("progress"));
}

}  // namespace cdpr::python
