// json.cpp - the benchmark's JSON writer (json.hpp).
#include "json.hpp"

#include <cmath>
#include <cstdio>

namespace ppj::bench {

std::string json_string(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
                    out += buf;
                } else {
                    out += c;
                }
        }
    }
    return out + "\"";
}

std::string json_number(double value) {
    if (!std::isfinite(value)) {
        return "null";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return buf;
}

Json& Json::add(const std::string& key, const std::string& raw_value) {
    separate();
    body_ += json_string(key) + ":" + raw_value;
    return *this;
}

Json& Json::push(const std::string& raw_value) {
    separate();
    body_ += raw_value;
    return *this;
}

void Json::separate() {
    if (!body_.empty()) {
        body_ += ",";
    }
}

}  // namespace ppj::bench
