// A small JSON writer with keys in the order they are added, so that the command line's
// --json output is the same bytes on every run (protobuf's Struct keeps its keys in a hash
// map and prints them in a different order each process).
//
//   Json o = Json::Object();
//   o.Add("ok", Json::Bool(true)).Add("name", Json::String("x"));
//   std::cout << o.Dump();   // {"ok":true,"name":"x"}
#ifndef MURAL_CLI_JSON_H_
#define MURAL_CLI_JSON_H_

#include <string>
#include <utility>
#include <vector>

namespace mural::cli {

class Json {
 public:
  static Json Object() { return Json(Kind::kObject); }
  static Json Array() { return Json(Kind::kArray); }
  static Json String(std::string s) {
    Json j(Kind::kString);
    j.text_ = std::move(s);
    return j;
  }
  static Json Number(double v);
  static Json Bool(bool b) {
    Json j(Kind::kRaw);
    j.text_ = b ? "true" : "false";
    return j;
  }

  Json& Add(std::string key, Json value) {
    members_.emplace_back(std::move(key), std::move(value));
    return *this;
  }
  Json& Push(Json value) {
    members_.emplace_back("", std::move(value));
    return *this;
  }
  std::string Dump() const;

 private:
  enum class Kind { kObject, kArray, kString, kRaw };
  explicit Json(Kind k) : kind_(k) {}
  Kind kind_;
  std::string text_;
  std::vector<std::pair<std::string, Json>> members_;
};

}  // namespace mural::cli

#endif  // MURAL_CLI_JSON_H_
