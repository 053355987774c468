// What the benchmarks share about the machine and its clocks: the processor's model name from
// /proc/cpuinfo ("unknown" elsewhere) and the calling thread's CPU time.
#pragma once

#include <time.h>

#include <fstream>
#include <string>

inline std::string cpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// The calling thread's CPU time in seconds: what a single-thread measurement times, free of what
// other processes on a shared machine take.
inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
