// json.hpp - the benchmark's small JSON writer: objects, arrays, strings, numbers, booleans, as
// text (Json::object().add("a", raw).str("b", "x").text()).
#pragma once

#include <cstdint>
#include <string>

namespace ppj::bench {

// `text` as a JSON string, quoted and escaped.
std::string json_string(const std::string& text);

// `value` with 6 significant digits, or null when it is not finite.
std::string json_number(double value);

// A JSON object or array built as text; add() takes a value already written as JSON.
class Json {
  public:
    static Json object() { return Json('{'); }
    static Json array() { return Json('['); }

    Json& add(const std::string& key, const std::string& raw_value);
    Json& add(const std::string& key, const char* text) { return add(key, json_string(text)); }
    Json& str(const std::string& key, const std::string& text) { return add(key, json_string(text)); }
    Json& num(const std::string& key, double value) { return add(key, json_number(value)); }
    Json& integer(const std::string& key, std::uint64_t value) { return add(key, std::to_string(value)); }
    Json& boolean(const std::string& key, bool value) { return add(key, std::string(value ? "true" : "false")); }
    Json& push(const std::string& raw_value);
    std::string text() const { return std::string(1, open_) + body_ + (open_ == '{' ? "}" : "]"); }

  private:
    explicit Json(char open) : open_(open) {}
    void separate();

    char open_;
    std::string body_;
};

}  // namespace ppj::bench
