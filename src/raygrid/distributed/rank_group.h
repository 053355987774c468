// The ranks of an MPI launch, initialized on construction and finalized on destruction, and what
// the render needs of them besides the frame itself: who we are and whether every rank is ready.
#pragma once

#include <string>

namespace raygrid {

class RankGroup {
 public:
  // Initializes MPI (only the calling thread talks to it). Throws std::runtime_error when MPI
  // sees another number of ranks than the launcher started, std::logic_error without MPI.
  explicit RankGroup(int launchedRanks);
  ~RankGroup();
  RankGroup(const RankGroup&) = delete;
  RankGroup& operator=(const RankGroup&) = delete;

  int rank() const { return m_rank; }
  int size() const { return m_size; }
  const std::string& host() const { return m_host; }

  // Every rank says whether it failed; all learn the lowest rank that did, or -1 when none did.
  int firstFailure(bool failed);

  // Whether this build has MPI at all.
  static bool builtIn();

 private:
  int m_rank = 0, m_size = 1;
  std::string m_host;
};

}  // namespace raygrid
