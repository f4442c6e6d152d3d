// Run checkpoints: one binary file, DIR/checkpoint/checkpoint.bin, holding everything `rivulet resume`
// needs to continue a run bit for bit: the resolved scene, the run's options, where its output stands and
// the simulation's carried state (Simulation::save_state). Written durably and atomically (a temporary
// file, fsync, rename, fsync of the directory), so a crash at any moment leaves the previous checkpoint
// whole. Layout (little-endian):
//
//     header   "RIVCKPT\n" | u32 format version | u32 0x01020304 (byte order) | string Rivulet version |
//              u32 dimension | u64 fluid particles | u64 boundary particles | u64 payload bytes |
//              u32 CRC-32 of the payload
//     payload  string run (JSON: options, output schedule, tables so far) | string scene (JSON) |
//              u64 blocks | per block: string name, u64 bytes, the bytes
//
// where a string is a u32 length and its bytes. A checkpoint of another format or Rivulet version, or one
// that is truncated or fails its checksum, is refused with a CheckpointError naming the file.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/output.h"
#include "simulation.h"

namespace rivulet {

/// The checkpoint file format this build reads and writes.
constexpr uint32_t kCheckpointFormat = 1;

/// A checkpoint that cannot be read or does not fit; the message starts with the file's path.
class CheckpointError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Everything a checkpoint holds.
struct Checkpoint {
    std::string scene_json;       ///< The run's resolved scene (scene_to_json), end time and output included.
    std::string scene_name;       ///< The scene's short name, for messages.
    int threads = 0;              ///< --threads of the run (0: all hardware threads).
    double checkpoint_every = 0;  ///< --checkpoint-every (s of simulated time).
    double next_checkpoint = 0;   ///< Simulated time of the next checkpoint (s).
    uint64_t next_frame = 0;      ///< k of the next output instant start_time + k output.interval.
    double time = 0;              ///< Simulated time of the state (s).
    OutputProgress output;        ///< The output directory's tables so far.
    int dimension = 2;            ///< 2 or 3.
    uint64_t fluid_count = 0;     ///< Fluid particles.
    uint64_t boundary_count = 0;  ///< Boundary particles.
    std::vector<StateBlock> state;  ///< Simulation::save_state().
};

/// DIR/checkpoint/checkpoint.bin for an output directory DIR.
std::string checkpoint_file(const std::string& out_dir);

/// The file's bytes for `checkpoint`.
std::string encode_checkpoint(const Checkpoint& checkpoint);
/// Reads encode_checkpoint()'s bytes; `path` starts every error message. Throws CheckpointError.
Checkpoint decode_checkpoint(const std::string& bytes, const std::string& path);

/// Writes `checkpoint` to checkpoint_file(out_dir) durably and atomically, creating the folder; the file
/// there before stays as it was on any error. Throws IoError naming the file.
void write_checkpoint(const std::string& out_dir, const Checkpoint& checkpoint);
/// Reads checkpoint_file(out_dir). Throws CheckpointError naming the file.
Checkpoint read_checkpoint(const std::string& out_dir);

/// CRC-32 (IEEE 802.3, the zlib polynomial) of n bytes.
uint32_t crc32(const void* data, size_t n);

}  // namespace rivulet
