#pragma once
// A run's checkpoint (`DIR/checkpoint.json`): everything the next step depends on, so that
// `malha simulate --resume DIR` continues with frames bit-identical to an uninterrupted run.
// The scene's text is kept in it (a later edit of the file does not change the run), and
// every file the scene read with a hash of its contents (a resume over a changed mesh is
// refused); doubles are written with enough digits to read back exactly.
#include <string>

#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"

namespace malha::io {

struct Checkpoint {
  std::string malha_version;  ///< the program that wrote it (version()); a resume needs the same
  std::string scene_file, scene_text;
  /// The files the scene read when the run started, with their contents' hashes.
  std::vector<InputFile> inputs;
  double dt = 0;
  long steps_requested = 0, output_every = 0, checkpoint_every = 0;
  long step = 0, frames = 0;  ///< steps done; frames written (the next frame's number)
  State state;
  Simulation::Snapshot simulation;
  double max_drift = 0, max_gap = 0, frame_distance = 0, wall_seconds = 0;
};

/// Writes atomically. Throws Error.
void write_checkpoint(const std::string& path, const Checkpoint& c);
/// Throws InputError (`FILE: what is wrong`) for a missing or damaged checkpoint.
Checkpoint read_checkpoint(const std::string& path);
/// The same for a checkpoint's text, named `path` in messages.
Checkpoint parse_checkpoint(const std::string& text, const std::string& path);

}  // namespace malha::io
