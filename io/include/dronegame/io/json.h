#pragma once
// A small JSON writer with deterministic formatting (key order as written, fixed precision).

#include <string>
#include <vector>

namespace dronegame {

class JsonWriter {
 public:
  JsonWriter& BeginObject(const char* key = nullptr);
  JsonWriter& EndObject();
  JsonWriter& BeginArray(const char* key = nullptr);
  JsonWriter& EndArray();
  JsonWriter& Field(const char* key, double v);
  JsonWriter& Field(const char* key, long long v);
  JsonWriter& Field(const char* key, int v) { return Field(key, static_cast<long long>(v)); }
  JsonWriter& Field(const char* key, bool v);
  JsonWriter& Field(const char* key, const std::string& v);
  JsonWriter& Field(const char* key, const char* v) { return Field(key, std::string(v)); }
  JsonWriter& Null(const char* key);
  JsonWriter& Value(double v) { return Field(nullptr, v); }
  JsonWriter& Value(long long v) { return Field(nullptr, v); }
  JsonWriter& Value(const std::string& v) { return Field(nullptr, v); }
  const std::string& str() const { return out_; }

 private:
  void Prefix(const char* key);
  JsonWriter& Open(const char* key, char bracket);
  JsonWriter& Close(char bracket);
  std::string out_;
  std::vector<bool> first_;
};

std::string JsonEscape(const std::string& s);
/// Shortest text that reads back as the same double; non-finite values become null.
std::string FormatDouble(double v);
/// A simulated instant as the CSV logs write it (10 significant digits, "%.10g"): a time the
/// summary or drones.csv gives (a drone lost at step 61 of 0.1 s: 6.1, not 61 x 0.1 =
/// 6.1000000000000005) then joins exactly with trajectories.csv's time_s. Non-finite as it is.
double AsLoggedTime(double t_s);

}  // namespace dronegame
