#pragma once
// Minimal logger: warnings and info lines on stderr. Thread-safe; --quiet silences info and
// progress but never warnings or errors.

#include <string>

namespace mdlc::log {

enum class Level { Error, Warn, Info };

void setQuiet(bool quiet);
bool quiet();
void error(const std::string& msg);
void warn(const std::string& msg);
void info(const std::string& msg);
/// Number of warnings emitted so far (tests use it to check that a warning was raised).
int warningCount();

}  // namespace mdlc::log
