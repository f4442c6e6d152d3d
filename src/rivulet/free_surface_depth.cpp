#include "free_surface_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace rivulet {

namespace {

// Two unit vectors spanning the plane normal to `up` (one in 2D).
template <int D>
void horizontal_axes(const Vec<D>& up, Vec<D> axes[2]) {
    if constexpr (D == 2) {
        axes[0] = Vec<2>{up[1], -up[0]};
    } else {
        // The coordinate axis least aligned with up, made orthogonal to it; the second axis is up x first.
        int k = 0;
        for (int a = 1; a < 3; ++a) k = std::fabs(up[a]) < std::fabs(up[k]) ? a : k;
        Vec<3> e{};
        e[k] = 1.0f;
        e -= up * dot(e, up);
        e *= 1.0f / length(e);
        axes[0] = e;
        axes[1] = Vec<3>{up[1] * e[2] - up[2] * e[1], up[2] * e[0] - up[0] * e[2], up[0] * e[1] - up[1] * e[0]};
    }
}

}  // namespace

template <int D>
void free_surface_depths(const Vec<D>* x, size_t n, const Vec<D>& up, float spacing, float* depth) {
    Vec<D> axes[2];
    horizontal_axes<D>(up, axes);
    struct Entry {
        int64_t column;
        float height;
        uint32_t index;
    };
    std::vector<Entry> entries(n);
    const float inv = 1.0f / spacing;
    for (size_t i = 0; i < n; ++i) {
        int64_t column = static_cast<int64_t>(std::floor(dot(x[i], axes[0]) * inv));
        if constexpr (D == 3) {
            column = column * (int64_t{1} << 32) + static_cast<int64_t>(std::floor(dot(x[i], axes[1]) * inv));
        }
        entries[i] = {column, dot(x[i], up), static_cast<uint32_t>(i)};
    }
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return a.column != b.column ? a.column < b.column : (a.height != b.height ? a.height < b.height : a.index < b.index);
    });
    const float gap = kSurfaceRunGap * spacing;
    size_t begin = 0;
    while (begin < n) {
        // [begin, end): one run of one column.
        size_t end = begin + 1;
        while (end < n && entries[end].column == entries[begin].column &&
               entries[end].height - entries[end - 1].height <= gap) {
            ++end;
        }
        const float surface = entries[end - 1].height + 0.5f * spacing;
        for (size_t k = begin; k < end; ++k) depth[entries[k].index] = surface - entries[k].height;
        begin = end;
    }
}

template void free_surface_depths<2>(const Vec<2>*, size_t, const Vec<2>&, float, float*);
template void free_surface_depths<3>(const Vec<3>*, size_t, const Vec<3>&, float, float*);

}  // namespace rivulet
