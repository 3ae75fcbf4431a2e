#include "common/json_io.h"

namespace simloid {

std::string DumpJson(const Json& value, int indent) {
  return value.dump(indent, ' ', /*ensure_ascii=*/false, Json::error_handler_t::replace);
}

const Json* Member(const Json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

Result<Json> ParseJson(std::string_view text) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error
    // while parsing object - unexpected '}'; expected string literal": the id is noise here.
    std::string_view what = e.what();
    if (const size_t end = what.find("] ");
        what.starts_with("[json.exception.") && end != std::string_view::npos)
      what.remove_prefix(end + 2);
    return MakeError("JSON " + std::string(what));
  }
}

}  // namespace simloid
