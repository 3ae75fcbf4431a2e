#include "common/json.h"

#include <charconv>
#include <cmath>
#include <cctype>
#include <cstdio>

namespace simloid::json {

const Value* Value::find(std::string_view key) const {
  if (!is_object()) return nullptr;
  for (const auto& [k, v] : as_object())
    if (k == key) return &v;
  return nullptr;
}

Value& Value::set(std::string key, Value v) {
  Object& o = as_object();
  for (auto& [k, existing] : o)
    if (k == key) return existing = std::move(v);
  o.emplace_back(std::move(key), std::move(v));
  return o.back().second;
}

namespace {

void WriteString(const std::string& s, std::string& out) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}

void Write(const Value& v, int indent, int depth, std::string& out) {
  auto newline = [&](int d) {
    if (indent < 0) return;
    out += '\n';
    out.append(static_cast<size_t>(indent * d), ' ');
  };
  if (v.is_null()) {
    out += "null";
  } else if (v.is_bool()) {
    out += v.as_bool() ? "true" : "false";
  } else if (v.is_number()) {
    double d = v.as_number();
    if (!std::isfinite(d)) {
      out += "null";
    } else {
      char buf[64];
      auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), d);
      out.append(buf, ec == std::errc() ? end : buf);
    }
  } else if (v.is_string()) {
    WriteString(v.as_string(), out);
  } else if (v.is_array()) {
    const Array& a = v.as_array();
    out += '[';
    for (size_t i = 0; i < a.size(); ++i) {
      if (i) out += indent < 0 ? "," : ",";
      newline(depth + 1);
      Write(a[i], indent, depth + 1, out);
    }
    if (!a.empty()) newline(depth);
    out += ']';
  } else {
    const Object& o = v.as_object();
    out += '{';
    for (size_t i = 0; i < o.size(); ++i) {
      if (i) out += ',';
      newline(depth + 1);
      WriteString(o[i].first, out);
      out += indent < 0 ? ":" : ": ";
      Write(o[i].second, indent, depth + 1, out);
    }
    if (!o.empty()) newline(depth);
    out += '}';
  }
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Result<Value> ParseDocument() {
    auto v = ParseValue(0);
    if (!v) return v;
    SkipSpace();
    if (pos_ != text_.size()) return Fail("unexpected trailing characters");
    return v;
  }

 private:
  Error Fail(const std::string& what) const {
    return MakeError("JSON at offset " + std::to_string(pos_) + ": " + what);
  }
  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' ||
                                   text_[pos_] == '\r' || text_[pos_] == '\t'))
      ++pos_;
  }
  bool Consume(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  Result<Value> ParseValue(int depth) {
    if (depth > 200) return Fail("nesting too deep");
    SkipSpace();
    if (pos_ >= text_.size()) return Fail("unexpected end");
    char c = text_[pos_];
    if (c == '{') return ParseObject(depth);
    if (c == '[') return ParseArray(depth);
    if (c == '"') {
      auto s = ParseString();
      if (!s) return s.error();
      return Value(std::move(*s));
    }
    if (Consume("true")) return Value(true);
    if (Consume("false")) return Value(false);
    if (Consume("null")) return Value(nullptr);
    return ParseNumber();
  }

  Result<Value> ParseNumber() {
    size_t start = pos_;
    while (pos_ < text_.size() &&
           (std::isdigit(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '-' ||
            text_[pos_] == '+' || text_[pos_] == '.' || text_[pos_] == 'e' || text_[pos_] == 'E'))
      ++pos_;
    if (start == pos_) return Fail("expected a value");
    double d = 0;
    auto [end, ec] = std::from_chars(text_.data() + start, text_.data() + pos_, d);
    if (ec != std::errc() || end != text_.data() + pos_) {
      pos_ = start;
      return Fail("bad number");
    }
    return Value(d);
  }

  Result<std::string> ParseString() {
    ++pos_;  // opening quote
    std::string out;
    while (pos_ < text_.size()) {
      char c = text_[pos_++];
      if (c == '"') return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) break;
      char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (pos_ + 4 > text_.size()) return Fail("bad \\u escape");
          unsigned code = 0;
          auto [end, ec] = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4, code, 16);
          if (ec != std::errc() || end != text_.data() + pos_ + 4) return Fail("bad \\u escape");
          pos_ += 4;
          // UTF-8 encode the BMP code point; surrogate pairs are not needed by our outputs.
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default: return Fail("bad escape");
      }
    }
    return Fail("unterminated string");
  }

  Result<Value> ParseArray(int depth) {
    ++pos_;
    Array a;
    SkipSpace();
    if (Consume("]")) return Value(std::move(a));
    while (true) {
      auto v = ParseValue(depth + 1);
      if (!v) return v;
      a.push_back(std::move(*v));
      SkipSpace();
      if (Consume(",")) continue;
      if (Consume("]")) return Value(std::move(a));
      return Fail("expected , or ]");
    }
  }

  Result<Value> ParseObject(int depth) {
    ++pos_;
    Value o{Object{}};
    SkipSpace();
    if (Consume("}")) return o;
    while (true) {
      SkipSpace();
      if (pos_ >= text_.size() || text_[pos_] != '"') return Fail("expected a key");
      auto key = ParseString();
      if (!key) return key.error();
      SkipSpace();
      if (!Consume(":")) return Fail("expected :");
      auto v = ParseValue(depth + 1);
      if (!v) return v;
      o.set(std::move(*key), std::move(*v));
      SkipSpace();
      if (Consume(",")) continue;
      if (Consume("}")) return o;
      return Fail("expected , or }");
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
};

}  // namespace

std::string Dump(const Value& value, int indent) {
  std::string out;
  Write(value, indent, 0, out);
  return out;
}

Result<Value> Parse(std::string_view text) { return Parser(text).ParseDocument(); }

}  // namespace simloid::json
