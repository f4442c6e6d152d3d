// Append-only buffer for the per-chunk neighbour lists of the density pass: the capacity check is made once
// per grid row (for all the row's candidates) instead of once per neighbour, and the write itself is a
// plain store (std::vector::push_back left its growth path as a call in that loop: ~3% of a DFSPH step).
//
//     ListBuffer<uint32_t> list;
//     list.clear();
//     list.reserve_more(candidates);   // then at most `candidates` appends
//     list.append(j);
#pragma once
#include <cstddef>
#include <vector>

namespace rivulet {

/// A growable array whose appends do not check capacity; reserve_more() does, for a batch.
template <class T>
class ListBuffer {
public:
    /// Drops the entries, keeps the storage.
    void clear() { size_ = 0; }
    /// Makes room for `count` more appends. Grows by 1/8 beyond the need (not 2x: a chunk's list has
    /// about the same length every step, so the capacity settles after a few steps, and doubling left up
    /// to half of it unused: +85 B per particle on the 160k 3D dam break).
    void reserve_more(size_t count) {
        if (size_ + count > storage_.size()) {
            const size_t want = size_ + count + (size_ + count) / 8;
            storage_.reserve(want);  // exactly: resize alone would double the capacity
            storage_.resize(want);
        }
    }
    /// Makes room for `count` entries in all, exactly (for a first fill whose size is known roughly: the
    /// growth of reserve_more() by 1/8 at a time would copy the buffer some 50 times on its way there).
    void reserve_total(size_t count) {
        if (count > storage_.size()) {
            storage_.reserve(count);
            storage_.resize(count);
        }
    }
    /// Appends v; reserve_more() must have made room.
    void append(const T& v) { storage_[size_++] = v; }
    /// Where the next append goes, for writing a batch of entries in place (within the room reserve_more()
    /// made); resize_to() then counts them.
    T* tail() { return storage_.data() + size_; }
    /// Sets the number of entries to n (at most what reserve_more() made room for).
    void resize_to(size_t n) { size_ = n; }
    /// Number of entries.
    size_t size() const { return size_; }
    /// The entries.
    const T* data() const { return storage_.data(); }
    /// Bytes held.
    size_t memory_bytes() const { return storage_.capacity() * sizeof(T); }

private:
    std::vector<T> storage_;
    size_t size_ = 0;
};

}  // namespace rivulet
