// `satsim info FILE` (what a recording holds), `satsim plot DIR` (the scenario's figures from a run's
// recording) and the scenario's gnuplot scripts after a run.
#pragma once

#include <string>

#include "satsim/runtime/scenario.h"

namespace satsim::launcher {

// Topics, types, counts, time span and rates of a recording; exit code (2: not a readable recording).
int PrintInfo(const std::string& file);

// Runs each of the scenario's gnuplot scripts with `dir` set to the run's folder (PNGs in DIR/plots/); a
// failing script is reported, the run's result stands.
void MakePlots(const runtime::Scenario& sc, const std::string& dir);

// The evaluators run again, fed by a replay of DIR/record.db, then MakePlots; metrics compared with the
// run's summary.json. Exit code.
int PlotFromRecording(const std::string& dir, std::string scenario_path);

}  // namespace satsim::launcher
