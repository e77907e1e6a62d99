// The experiment in stages and shards, for clusters (README "Running on a cluster"): the same
// work as RunExperiment, cut along its real dependencies
//   1. human       sharded: the footstep frames of every recording, in pieces of piece_frames;
//   2. thresholds  one step: joins the human pieces into DIR/human/NAME.json, derives thresholds;
//   3. auto        sharded: the footstep frames again, auto on each piece (a P.sqlite per piece);
//   4. report      one step: joins the auto pieces into DIR/auto/NAME.json|sqlite, the report and
//                  experiment.json.
// Piece i of a stage belongs to shard i mod N. Each piece is written atomically with a content
// hash of everything it was made from (version, config, recording, annotations, options, frames,
// and for auto the thresholds); a piece whose hash matches is skipped, so a requeued shard redoes
// only what was lost. The joined outputs are the one-machine experiment's, byte for byte.
#pragma once

#include <string>
#include <vector>

#include "trailpatch/study/experiment.h"

namespace trailpatch {

enum class ExperimentStage { kHuman, kThresholds, kAuto, kReport };
const char* StageName(ExperimentStage stage);  // "human", "thresholds", "auto", "report"
// Throws a one-line error naming the valid stages.
ExperimentStage ParseStage(const std::string& name);
bool IsSharded(ExperimentStage stage);  // human and auto.

struct Shard {
  int index = 0, count = 1;  // K of N, 0 <= K < N.
};
// "K/N"; a one-line error for anything else or K outside 0..N-1.
Shard ParseShard(const std::string& spec);

struct StageRun {
  size_t pieces_run = 0, pieces_skipped = 0;  // This shard's (sharded stages).
  ExperimentResult result;                    // The report step's.
};

// Runs shard `shard` of a sharded stage, or a one-step stage (shard 0/1 only). A one-step stage
// with pieces missing, failed or made from other inputs is a one-line error naming them.
StageRun RunExperimentStage(const std::string& config_path, const std::string& out_dir,
                            const ExperimentOptions& options, ExperimentStage stage, Shard shard);

// Every piece and step and its state: done, missing, failed (with the error) or stale (made
// from other inputs than the config's now), read from the files, never from a scheduler.
struct PieceStatus {
  std::string stage, piece, state, detail;
};
std::vector<PieceStatus> ExperimentStatus(const std::string& config_path, const std::string& out_dir,
                                          const ExperimentOptions& options);

// The number of pieces of a sharded stage (so N can be chosen, and scripts written).
size_t ExperimentPieces(const std::string& config_path, const std::string& out_dir,
                        const ExperimentOptions& options, ExperimentStage stage);

}  // namespace trailpatch
