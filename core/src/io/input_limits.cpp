#include "cdpr/io/input_limits.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "cdpr/io/input_files.hpp"
#include "cdpr/model/errors.hpp"

namespace cdpr {

void check_input_file(const std::string& path, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return;  // the caller's open reports it in its own words
  if (!fs::is_regular_file(st))
    throw ConfigError(path +
                      ": cannot open file (not a regular file: a folder, FIFO or device is not "
                      "read as input)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw ConfigError(path + ": cannot open file (" + ec.message() + ")");
  if (size > max_bytes)
    throw ConfigError(path + ": file size " + std::to_string(size) + " bytes is more than the " +
                      std::to_string(max_bytes) + "-byte limit for this kind of input");
  note_input_file(path);  // a study's identity holds its inputs by content
}

bool parse_finite_number(const std::string& text, double& value) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') {  // from_chars takes no leading '+'; "+-0.05" is not -0.05
    ++b;
    if (b != e && *b == '-') return false;
  }
  double v = 0.0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return false;
  value = v;
  return true;
}

bool is_valid_utf8(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    unsigned min = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, min = 0x80, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min = 0x800, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min = 0x10000, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + static_cast<std::size_t>(extra) >= n) return false;
    for (int k = 1; k <= extra; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(extra) + 1;
  }
  return true;
}

}  // namespace cdpr
