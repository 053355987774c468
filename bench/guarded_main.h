// A benchmark's main: runs it, and turns an exception (a scene that does not load, a peer that
// fails) into one line naming the program, and exit status 1.
#pragma once

#include <cstdio>
#include <exception>

template <class Run>
int guardedMain(const char* program, Run run, int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 1;
  }
}
