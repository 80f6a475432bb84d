#include "dronegame/io/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace dronegame {

std::string FormatDouble(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

double AsLoggedTime(double t_s) {
  if (!std::isfinite(t_s)) return t_s;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", t_s);
  return std::strtod(buf, nullptr);
}

std::string JsonEscape(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    switch (ch) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", ch);
          o += b;
        } else {
          o += ch;
        }
    }
  }
  return o + "\"";
}

void JsonWriter::Prefix(const char* key) {
  if (!first_.empty()) {
    if (!first_.back()) out_ += ",";
    first_.back() = false;
    out_ += "\n" + std::string(2 * first_.size(), ' ');
  }
  if (key) out_ += JsonEscape(key) + ": ";
}

JsonWriter& JsonWriter::Open(const char* key, char bracket) {
  Prefix(key);
  out_ += bracket;
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::Close(char bracket) {
  const bool empty = first_.back();
  first_.pop_back();
  if (!empty) out_ += "\n" + std::string(2 * first_.size(), ' ');
  out_ += bracket;
  if (first_.empty()) out_ += "\n";
  return *this;
}

JsonWriter& JsonWriter::BeginObject(const char* key) { return Open(key, '{'); }
JsonWriter& JsonWriter::EndObject() { return Close('}'); }
JsonWriter& JsonWriter::BeginArray(const char* key) { return Open(key, '['); }
JsonWriter& JsonWriter::EndArray() { return Close(']'); }

JsonWriter& JsonWriter::Field(const char* key, double v) {
  Prefix(key);
  out_ += FormatDouble(v);
  return *this;
}

JsonWriter& JsonWriter::Field(const char* key, long long v) {
  Prefix(key);
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::Field(const char* key, bool v) {
  Prefix(key);
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Field(const char* key, const std::string& v) {
  Prefix(key);
  out_ += JsonEscape(v);
  return *this;
}

JsonWriter& JsonWriter::Null(const char* key) {
  Prefix(key);
  out_ += "null";
  return *this;
}

}  // namespace dronegame
