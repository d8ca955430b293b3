// machine.cpp - the date, machine and backends of the benchmark's documents (machine.hpp).
#include "machine.hpp"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include "internal.hpp"
#include "json.hpp"

namespace ppj::bench {

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string machine_json() {
    return Json::object()
        .str("cpu", ppj::cpu_model())
        .integer("hardware_threads", std::thread::hardware_concurrency())
        .text();
}

std::string backends_json() {
    Json list = Json::array();
    for (const auto& info : ppj::backends()) {
        list.push(Json::object()
                      .str("name", info.name)
                      .boolean("available", info.available)
                      .str("device", info.device)
                      .str("reason", info.reason)
                      .text());
    }
    return list.text();
}

bool write_document(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text << "\n";
    if (!out) {
        std::fprintf(stderr, "ppj_core_bench: cannot write %s\n", path.c_str());
        return false;
    }
    std::printf("\nwrote %s\n", path.c_str());
    return true;
}

}  // namespace ppj::bench
