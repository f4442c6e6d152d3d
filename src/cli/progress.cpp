#include "cli/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace rivulet::cli {

std::string grouped(uint64_t n) {
    std::string digits = std::to_string(n), out;
    for (size_t i = 0; i < digits.size(); ++i) {
        out += digits[i];
        const size_t left = digits.size() - 1 - i;
        if (left > 0 && left % 3 == 0) out += ',';
    }
    return out;
}

std::string duration_text(double s) {
    char buf[64];
    if (!std::isfinite(s) || s < 0) return "?";
    if (s < 60) std::snprintf(buf, sizeof buf, "%.1f s", s);
    else if (s < 3600) std::snprintf(buf, sizeof buf, "%d min %02d s", int(s / 60), int(std::fmod(s, 60)));
    else std::snprintf(buf, sizeof buf, "%d h %02d min", int(s / 3600), int(std::fmod(s, 3600) / 60));
    return buf;
}

ProgressBar::ProgressBar(bool enabled, double start, double end, size_t particles)
    : enabled_(enabled), start_(start), end_(end), particles_(particles),
      began_(std::chrono::steady_clock::now()), last_draw_(began_) {}

void ProgressBar::update(double time, uint64_t steps, bool force) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    drawn_ = true;
    const double wall = std::chrono::duration<double>(now - began_).count();
    const double fraction = end_ > start_ ? std::min(1.0, std::max(0.0, (time - start_) / (end_ - start_))) : 1.0;
    constexpr int width = 24;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(width - filled), '-');
    const double rate = wall > 0 ? static_cast<double>(steps) / wall : 0.0;
    const double eta = fraction > 0 ? wall * (1.0 - fraction) / fraction : -1.0;
    std::fprintf(stderr, "\r[%s] %.3f / %.3f s  %s steps  %.0f steps/s  %s particles  ETA %s\x1b[K", bar.c_str(),
                 time, end_, grouped(steps).c_str(), rate, grouped(particles_).c_str(), duration_text(eta).c_str());
    std::fflush(stderr);
}

void ProgressBar::finish() {
    if (!enabled_ || !drawn_) return;
    std::fprintf(stderr, "\r\x1b[K");
    std::fflush(stderr);
}

}  // namespace rivulet::cli
