// What the benchmarks print about the machine they measured on.
// The processor's model name from /proc/cpuinfo ("unknown" elsewhere).
#pragma once

#include <fstream>
#include <string>

inline std::string cpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}
