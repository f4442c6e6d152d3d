// The progress bar of `rivulet run`, on stderr.
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace rivulet::cli {

/// Draws "simulated time / end, steps, steps/s, particles, ETA" on one stderr line, at most ten times a
/// second; does nothing when disabled (not a terminal, or --quiet).
class ProgressBar {
public:
    /// A bar for a run from `start` to `end` simulated seconds.
    ProgressBar(bool enabled, double start, double end, size_t particles);
    /// Redraws if the last draw is older than 0.1 s (or `force`).
    void update(double time, uint64_t steps, bool force = false);
    /// Clears the line.
    void finish();

private:
    bool enabled_;
    double start_, end_;
    size_t particles_;
    std::chrono::steady_clock::time_point began_, last_draw_;
    bool drawn_ = false;
};

/// "1,234,567".
std::string grouped(uint64_t n);
/// "1 h 02 min", "3 min 05 s", "12.3 s".
std::string duration_text(double seconds);

}  // namespace rivulet::cli
