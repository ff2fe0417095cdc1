// FaceList: the list of faces at one vertex (ZipMesh::vertex_faces), with room for a short list
// inside the object itself. Most vertices of a range scan have six faces or fewer: their list is
// read from the same cache line that says how long it is, where a std::vector first reads its
// header and then its heap block (two misses per fan walk, and one heap block per vertex). Longer
// lists move to the heap, as a vector does. The entries keep the order they were added in.
#pragma once

#include <meshzipper/types.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

namespace meshzipper::zip {

// Aligned to its size: a list never straddles two cache lines (a vector's block from malloc is
// 16-aligned only, which would split every other list).
class alignas(32) FaceList {
public:
    /// Entries held inside the object: 6 keeps it at 32 bytes, two lists per cache line.
    static constexpr std::uint32_t kInline = 6;

    FaceList() = default;
    FaceList(const FaceList& other) { assign_from(other); }
    FaceList(FaceList&& other) noexcept { take_from(other); }
    FaceList& operator=(const FaceList& other) {
        if (this != &other) {
            release();
            assign_from(other);
        }
        return *this;
    }
    FaceList& operator=(FaceList&& other) noexcept {
        if (this != &other) {
            release();
            take_from(other);
        }
        return *this;
    }
    ~FaceList() { release(); }

    std::size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    Index* data() { return on_heap() ? heap_ : inline_; }
    const Index* data() const { return on_heap() ? heap_ : inline_; }
    Index* begin() { return data(); }
    Index* end() { return data() + size_; }
    const Index* begin() const { return data(); }
    const Index* end() const { return data() + size_; }
    Index operator[](std::size_t i) const { return data()[i]; }
    Index front() const { return data()[0]; }
    Index back() const { return data()[size_ - 1]; }

    void reserve(std::size_t n) {
        if (n > capacity_) grow_to(static_cast<std::uint32_t>(n));
    }
    void push_back(Index f) {
        if (size_ == capacity_) grow_to(2 * capacity_);
        data()[size_++] = f;
    }
    /// Drops the entries for which drop(f) holds; the others keep their order.
    template <class Pred>
    void erase_if(Pred&& drop) {
        Index* const first = data();
        size_ = static_cast<std::uint32_t>(std::remove_if(first, first + size_, drop) - first);
    }
    /// Drops every entry equal to f; the others keep their order.
    void erase(Index f) {
        erase_if([f](Index g) { return g == f; });
    }

private:
    bool on_heap() const { return capacity_ > kInline; }
    void grow_to(std::uint32_t n) {
        auto* block = new Index[n];
        std::memcpy(block, data(), size_ * sizeof(Index));
        if (on_heap()) delete[] heap_;
        heap_ = block;
        capacity_ = n;
    }
    void release() {
        if (on_heap()) delete[] heap_;
        size_ = 0;
        capacity_ = kInline;
    }
    void assign_from(const FaceList& other) {
        reserve(other.size_);
        std::memcpy(data(), other.data(), other.size_ * sizeof(Index));
        size_ = other.size_;
    }
    void take_from(FaceList& other) {
        size_ = other.size_;
        capacity_ = other.capacity_;
        if (other.on_heap())
            heap_ = other.heap_;
        else
            std::memcpy(inline_, other.inline_, size_ * sizeof(Index));
        other.size_ = 0;
        other.capacity_ = kInline;
    }

    std::uint32_t size_ = 0;
    std::uint32_t capacity_ = kInline;
    union {
        Index inline_[kInline];
        Index* heap_;
    };
};

static_assert(sizeof(FaceList) == 32);

}  // namespace meshzipper::zip
