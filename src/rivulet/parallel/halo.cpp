#include "parallel/halo.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <type_traits>

#include "world.h"

namespace rivulet {

namespace {

// Adds the wall time of its scope to `seconds`.
class Timed {
public:
    explicit Timed(double& seconds) : s_(seconds), t0_(std::chrono::steady_clock::now()) {}
    ~Timed() { s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

private:
    double& s_;
    std::chrono::steady_clock::time_point t0_;
};

// Bytes of one particle's record: one entry of every per-particle array.
template <int D>
size_t record_bytes(World<D>& w) {
    size_t bytes = 0;
    w.for_each_particle_array([&](auto& a) { bytes += sizeof(typename std::decay_t<decltype(a)>::value_type); });
    return bytes;
}

// Appends particle i's record to out.
template <int D>
void pack(World<D>& w, size_t i, std::vector<char>& out) {
    w.for_each_particle_array([&](auto& a) {
        const char* p = reinterpret_cast<const char*>(&a[i]);
        out.insert(out.end(), p, p + sizeof(a[i]));
    });
}

// Appends the records in `in` to every per-particle array.
template <int D>
void unpack(World<D>& w, const std::vector<char>& in, size_t record) {
    const size_t count = in.size() / record;
    size_t offset = 0;
    w.for_each_particle_array([&](auto& a) {
        using T = typename std::decay_t<decltype(a)>::value_type;
        const size_t first = a.size();
        a.resize(first + count);
        for (size_t k = 0; k < count; ++k) std::memcpy(&a[first + k], in.data() + k * record + offset, sizeof(T));
        offset += sizeof(T);
    });
}

// Sends the `stride`-byte values[send[r][k]] to rank r and stores what rank r sent into values[recv[r][k]].
void exchange_bytes(Communicator& comm, const std::vector<std::vector<uint32_t>>& send,
                    const std::vector<std::vector<uint32_t>>& recv, void* values, size_t stride) {
    char* base = static_cast<char*>(values);
    const size_t ranks = send.size();
    std::vector<std::vector<char>> out(ranks);
    for (size_t r = 0; r < ranks; ++r) {
        out[r].resize(send[r].size() * stride);
        for (size_t k = 0; k < send[r].size(); ++k) std::memcpy(out[r].data() + k * stride, base + send[r][k] * stride, stride);
    }
    const std::vector<std::vector<char>> in = comm.exchange(out);
    for (size_t r = 0; r < ranks; ++r) {
        if (static_cast<int>(r) == comm.rank()) continue;
        for (size_t k = 0; k < recv[r].size(); ++k) std::memcpy(base + recv[r][k] * stride, in[r].data() + k * stride, stride);
    }
}

// exchange_bytes for an array of T.
template <class T>
void exchange_values(Communicator& comm, const std::vector<std::vector<uint32_t>>& send,
                     const std::vector<std::vector<uint32_t>>& recv, T* values) {
    exchange_bytes(comm, send, recv, values, sizeof(T));
}

}  // namespace

template <int D>
float Halo<D>::reach(const World<D>& w) const {
    // A little over H: a ghost test that errs on the side of sending covers the neighbour test r^2 < H^2.
    return w.c.H * (1.0f + 1e-4f);
}

template <int D>
void Halo<D>::before_sort(World<D>& w) {
    Timed timed(counters_.seconds);
    // Ghosts from the last step are dropped; the owned particles moved, some out of the subdomain.
    const size_t owned = w.owned_count();
    w.for_each_particle_array([&](auto& a) { a.resize(owned); });
    w.set_ghost_count(0);
    if (!partitioned_) {
        // Every rank built all particles: each keeps a block of them and the first partition sorts them out.
        const size_t n = w.fluid.size(), ranks = static_cast<size_t>(comm_.size()), me = static_cast<size_t>(comm_.rank());
        const size_t b = n * me / ranks, e = n * (me + 1) / ranks;
        w.for_each_particle_array([&](auto& a) {
            std::move(a.begin() + static_cast<std::ptrdiff_t>(b), a.begin() + static_cast<std::ptrdiff_t>(e), a.begin());
            a.resize(e - b);
        });
        repartition(w);
        partitioned_ = true;
    } else {
        migrate(w);
        const double mine = static_cast<double>(w.fluid.size());
        const std::vector<double> counts = comm_.all_gather(&mine, 1);
        double total = 0.0, largest = 0.0;
        for (double c : counts) {
            total += c;
            largest = std::max(largest, c);
        }
        if (largest > kRebalanceImbalance * total / static_cast<double>(counts.size())) {
            repartition(w);
            ++counters_.rebalances;
        }
    }
    send_ghosts(w);
}

template <int D>
void Halo<D>::repartition(World<D>& w) {
    rcb_ = rcb_partition<D>(comm_, w.fluid.x.data(), w.fluid.size());
    migrate(w);
    // The boundary's exchange lists: wall particles this rank's subdomain holds that lie within reach of
    // another rank's, and those of other ranks within reach of this one's (in index order on both sides).
    const size_t ranks = static_cast<size_t>(comm_.size());
    const int me = comm_.rank();
    const float r2 = reach(w) * reach(w);
    send_boundary_.assign(ranks, {});
    recv_boundary_.assign(ranks, {});
    for (size_t b = 0; b < w.boundary.size(); ++b) {
        const Vec<D>& x = w.boundary.x[b];
        const int owner = rcb_.owner(x);
        if (owner == me) {
            for (size_t r = 0; r < ranks; ++r)
                if (static_cast<int>(r) != me && rcb_.box[r].distance_squared(x) < r2) send_boundary_[r].push_back(static_cast<uint32_t>(b));
        } else if (rcb_.box[static_cast<size_t>(me)].distance_squared(x) < r2) {
            recv_boundary_[static_cast<size_t>(owner)].push_back(static_cast<uint32_t>(b));
        }
    }
}

template <int D>
void Halo<D>::migrate(World<D>& w) {
    Timed timed(counters_.migration_seconds);
    const size_t ranks = static_cast<size_t>(comm_.size());
    const int me = comm_.rank();
    const size_t record = record_bytes(w);
    std::vector<std::vector<char>> out(ranks);
    // Stable compaction of the particles that stay; the others are packed for their new owner.
    std::vector<uint32_t> keep;
    keep.reserve(w.fluid.size());
    for (size_t i = 0; i < w.fluid.size(); ++i) {
        const int owner = rcb_.owner(w.fluid.x[i]);
        if (owner == me) keep.push_back(static_cast<uint32_t>(i));
        else pack(w, i, out[static_cast<size_t>(owner)]);
    }
    counters_.migrated += w.fluid.size() - keep.size();
    if (keep.size() != w.fluid.size()) {
        w.for_each_particle_array([&](auto& a) {
            for (size_t k = 0; k < keep.size(); ++k) a[k] = a[keep[k]];
            a.resize(keep.size());
        });
    }
    const std::vector<std::vector<char>> in = comm_.exchange(out);
    for (size_t r = 0; r < ranks; ++r)
        if (static_cast<int>(r) != me) unpack(w, in[r], record);
}

template <int D>
void Halo<D>::send_ghosts(World<D>& w) {
    const size_t ranks = static_cast<size_t>(comm_.size());
    const int me = comm_.rank();
    const size_t record = record_bytes(w);
    const float r2 = reach(w) * reach(w);
    const size_t owned = w.fluid.size();
    send_.assign(ranks, {});
    recv_.assign(ranks, {});
    std::vector<std::vector<char>> out(ranks);
    for (size_t i = 0; i < owned; ++i)
        for (size_t r = 0; r < ranks; ++r)
            if (static_cast<int>(r) != me && rcb_.box[r].distance_squared(w.fluid.x[i]) < r2) {
                send_[r].push_back(static_cast<uint32_t>(i));
                pack(w, i, out[r]);
            }
    const std::vector<std::vector<char>> in = comm_.exchange(out);
    for (size_t r = 0; r < ranks; ++r) {
        if (static_cast<int>(r) == me) continue;
        const size_t first = w.fluid.size(), count = in[r].size() / record;
        unpack(w, in[r], record);
        for (size_t k = 0; k < count; ++k) recv_[r].push_back(static_cast<uint32_t>(first + k));
    }
    w.set_ghost_count(w.fluid.size() - owned);
    counters_.ghosts += w.fluid.size() - owned;
}

template <int D>
void Halo<D>::after_sort(World<D>& w) {
    Timed timed(counters_.seconds);
    const std::vector<uint32_t>& order = w.sort_order();  // new index -> old
    std::vector<uint32_t> now(order.size());
    for (size_t k = 0; k < order.size(); ++k) now[order[k]] = static_cast<uint32_t>(k);
    for (auto* lists : {&send_, &recv_})
        for (auto& list : *lists)
            for (uint32_t& i : list) i = now[i];
}

template <int D>
void Halo<D>::after_density(World<D>& w) {
    Timed timed(counters_.seconds);
    exchange_values(comm_, send_, recv_, w.fluid.rho.data());
}

template <int D>
void Halo<D>::after_boundary_density(World<D>& w) {
    Timed timed(counters_.seconds);
    exchange_values(comm_, send_boundary_, recv_boundary_, w.boundary.pressure_term.data());
}

template <int D>
void Halo<D>::exchange_ghost_values(void* values, size_t stride) {
    Timed timed(counters_.seconds);
    exchange_bytes(comm_, send_, recv_, values, stride);
}

template <int D>
void Halo<D>::exchange_boundary_values(void* values, size_t stride) {
    Timed timed(counters_.seconds);
    exchange_bytes(comm_, send_boundary_, recv_boundary_, values, stride);
}

template class Halo<2>;
template class Halo<3>;

}  // namespace rivulet
