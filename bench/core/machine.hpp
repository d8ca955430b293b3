// machine.hpp - what the benchmark's JSON documents say about the run: the date, the machine,
// the backends; and writing a document to its file.
#pragma once

#include <string>

namespace ppj::bench {

// The time now, UTC, as 2026-01-31T12:00:00Z.
std::string utc_now();

// {"cpu": ..., "hardware_threads": ...}
std::string machine_json();

// Every backend: name, available, device, reason.
std::string backends_json();

// `text` and a newline into `path`, then "wrote PATH" on stdout; false (and a line on stderr)
// when the file cannot be written.
bool write_document(const std::string& path, const std::string& text);

}  // namespace ppj::bench
