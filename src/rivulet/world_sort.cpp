// World<D>: the counting sort of the fluid particles into cell order, with every attribute.
#include "world.h"

#include "parallel/halo.h"

#include <algorithm>
#include <cstring>

namespace rivulet {

namespace {

// Gathers v into cell order: out[k] = v[order[k]].
template <class T>
void gather(JobSystem& jobs, std::vector<T>& v, const std::vector<uint32_t>& order, std::vector<T>& scratch) {
    scratch.resize(v.size());
    parallel_for(jobs, v.size(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) scratch[k] = v[order[k]];
    });
    v.swap(scratch);
}

// The bits of a 4-byte value as a float and back (no conversion), to keep entries of any 4-byte type in
// float storage: through a float store, not a byte store, which the compiler would have to assume changes
// every other value in memory (and reload them all).
template <class T>
float float_bits(T v) {
    static_assert(sizeof(T) == 4, "4-byte values");
    float f;
    std::memcpy(&f, &v, 4);
    return f;
}
template <class T>
T from_float_bits(float f) {
    T v;
    std::memcpy(&v, &f, 4);
    return v;
}

// The same as gather() for attributes of n 4-byte entries each (`attrs`: their data), D at a time through
// the D floats per entry of a scratch array of n vectors (attribute a of a batch in its floats
// [a n, (a + 1) n)): gathered into it, then copied back; two parallel loops per D attributes, not per one.
template <int D>
void gather_through(JobSystem& jobs, const std::vector<void*>& attrs, size_t n, const std::vector<uint32_t>& order,
                    std::vector<Vec<D>>& scratch) {
    static_assert(sizeof(Vec<D>) == D * sizeof(float), "D floats per scratch entry");
    scratch.resize(std::max(scratch.size(), n));
    float* out = reinterpret_cast<float*>(scratch.data());
    for (size_t first = 0; first < attrs.size(); first += D) {
        const size_t batch = std::min(attrs.size() - first, static_cast<size_t>(D));
        parallel_for(jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t a = 0; a < batch; ++a) {
                const char* v = static_cast<const char*>(attrs[first + a]);
                float* o = out + a * n;
                for (size_t k = b; k < e; ++k) {
                    float f;  // the entry's bits, stored as a float (see float_bits)
                    std::memcpy(&f, v + 4 * size_t{order[k]}, 4);
                    o[k] = f;
                }
            }
        });
        parallel_for(jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t a = 0; a < batch; ++a) std::memcpy(static_cast<char*>(attrs[first + a]) + 4 * b, out + a * n + b, 4 * (e - b));
        });
    }
}

}  // namespace

template <int D>
void World<D>::sort_particles() {
    list_valid_ = false;
    if (halo_) halo_->before_sort(*this);
    // Cell keys in parallel (the arithmetic of the sort) into the scratch array's bytes, then the serial
    // counting sort; then every attribute through the same scratch array.
    const size_t n = fluid.size();
    scratch_.resize(n);
    float* keys = reinterpret_cast<float*>(scratch_.data());
    // Ghosts sort into the grid's second group, after the owned particles (UniformGrid::set_groups).
    const size_t owned = owned_count();
    const uint32_t ghost_key = static_cast<uint32_t>(grid.cell_count());
    parallel_for(*jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) keys[i] = float_bits(grid.cell_of(fluid.x[i]) + (i < owned ? 0u : ghost_key));
    });
    grid.sort_by_keys(n, [&](size_t i) { return from_float_bits<uint32_t>(keys[i]); }, order_);
    gather(*jobs, fluid.x, order_, scratch_);
    gather(*jobs, fluid.v, order_, scratch_);
    gather(*jobs, fluid.a, order_, scratch_);
    std::vector<void*> attrs = {fluid.rho.data(), fluid.p.data(), fluid.id.data()};
    for (auto& attr : extra_) attrs.push_back(attr.data());
    gather_through(*jobs, attrs, n, order_, scratch_);
    if (halo_) halo_->after_sort(*this);
}

template class World<2>;
template class World<3>;

}  // namespace rivulet
