#include "cdpr/model/errors.hpp"

#include <cctype>
#include <cstddef>

namespace cdpr {

std::string cable_name(int index0) {
  return "cable " + std::to_string(index0 + 1) + " (cables[" + std::to_string(index0) + "])";
}

std::string name_cables(const std::string& text) {
  static const std::string key = "cables[";
  std::string out;
  std::size_t from = 0;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const bool word_start = at == 0 || !(std::isalnum(static_cast<unsigned char>(text[at - 1])) ||
                                         text[at - 1] == '_' || text[at - 1] == '.');
    std::size_t d = at + key.size(), e = d;
    while (e < text.size() && std::isdigit(static_cast<unsigned char>(text[e]))) ++e;
    if (!word_start || (at > 0 && text[at - 1] == '(') || e == d || e - d > 9 || e >= text.size() ||
        text[e] != ']')
      continue;
    // The path goes on through fields and indices: ".pulley.axis", "[2]".
    std::size_t end = e + 1;
    while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) ||
                                 text[end] == '_' || text[end] == '[' || text[end] == ']' ||
                                 (text[end] == '.' && end + 1 < text.size() &&
                                  std::isalpha(static_cast<unsigned char>(text[end + 1])))))
      ++end;
    const int i = std::stoi(text.substr(d, e - d));
    out += text.substr(from, at - from);
    out += "cable " + std::to_string(i + 1) + " (" + text.substr(at, end - at) + ")";
    from = end;
  }
  return out + text.substr(from);
}

}  // namespace cdpr
