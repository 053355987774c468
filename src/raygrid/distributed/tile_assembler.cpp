#include "raygrid/distributed/tile_assembler.h"

#include <stdexcept>

#include <fmt/format.h>

namespace raygrid {

TileAssembler::TileAssembler(const WorkPlan& plan)
    : m_plan(plan),
      m_film(plan.width(), plan.height()),
      m_nextPass(std::size_t(plan.tileCount()), 0),
      m_tilesPastPass(std::size_t(plan.passCount()), 0) {}

void TileAssembler::add(int unitIndex, const Renderer::TileSums& sums) {
  if (unitIndex < 0 || unitIndex >= m_plan.unitCount())
    throw std::runtime_error(fmt::format("raygrid: error: work unit {} is not part of this frame", unitIndex));
  const WorkUnit unit = m_plan.unit(unitIndex);
  if (unit.pass < m_nextPass[std::size_t(unit.tile)] || m_waiting.count(unitIndex))
    throw std::runtime_error(fmt::format("raygrid: error: work unit {} arrived twice", unitIndex));
  if (unit.pass > m_nextPass[std::size_t(unit.tile)]) {
    m_waiting.emplace(unitIndex, sums);
    return;
  }
  commit(unit, sums);
  // The passes of this tile that came early can follow now, in order.
  for (auto it = m_waiting.find(unitIndex + m_plan.tileCount()); it != m_waiting.end();
       it = m_waiting.find(unitIndex + m_plan.tileCount())) {
    unitIndex = it->first;
    commit(m_plan.unit(unitIndex), it->second);
    m_waiting.erase(it);
  }
}

void TileAssembler::commit(const WorkUnit& unit, const Renderer::TileSums& sums) {
  m_film.commitTile(unit.tile, sums.colour, sums.weight);
  ++m_nextPass[std::size_t(unit.tile)];
  ++m_unitsCommitted;
  m_samplesCommitted += std::uint64_t(m_plan.tilePixels(unit.tile)) * std::uint64_t(unit.endSample - unit.firstSample);
  // A tile's passes come in order, so passes complete in order too.
  if (++m_tilesPastPass[std::size_t(unit.pass)] == m_plan.tileCount()) ++m_passesComplete;
}

}  // namespace raygrid
