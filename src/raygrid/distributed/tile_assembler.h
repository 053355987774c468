// Rank 0's film: adds finished work units in the order one process would, whatever order they
// arrive in, so the image is byte-identical to a single-process render.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "raygrid/distributed/work_plan.h"
#include "raygrid/render/film.h"
#include "raygrid/render/renderer.h"

namespace raygrid {

// One process adds a tile's passes to the film in pass order (a barrier ends every pass), so a
// pixel's sums are (((0 + pass 0) + pass 1) + pass 2)…; floating-point addition is not
// associative, so a pass that arrives early waits here until the passes before it are in.
// Not thread-safe: the caller serializes add().
class TileAssembler {
 public:
  explicit TileAssembler(const WorkPlan& plan);

  void add(int unitIndex, const Renderer::TileSums& sums);

  const Film& film() const { return m_film; }
  std::uint64_t samplesCommitted() const { return m_samplesCommitted; }
  int passesComplete() const { return m_passesComplete; }
  bool complete() const { return m_unitsCommitted == m_plan.unitCount(); }
  std::size_t waiting() const { return m_waiting.size(); }

 private:
  void commit(const WorkUnit& unit, const Renderer::TileSums& sums);

  WorkPlan m_plan;
  Film m_film;
  std::vector<int> m_nextPass;                  // per tile: the pass it needs next
  std::vector<int> m_tilesPastPass;             // per pass: tiles committed for it
  std::map<int, Renderer::TileSums> m_waiting;  // early units by index
  std::uint64_t m_samplesCommitted = 0;
  int m_unitsCommitted = 0;
  int m_passesComplete = 0;
};

}  // namespace raygrid
