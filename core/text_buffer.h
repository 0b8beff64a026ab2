// Large text (a drawing's SVG) written through a cursor into one block from
// AllocateBig, so pages that earlier stages freed are reused populated, not
// faulted and zeroed anew. Views of it hold while it lives and does not grow.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <utility>

#include "core/big_vector.h"

namespace penrelief {

class TextBuffer {
 public:
  TextBuffer() = default;
  explicit TextBuffer(size_t capacity) { Grow(capacity); }
  TextBuffer(TextBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)),
        size_(std::exchange(o.size_, 0)),
        capacity_(std::exchange(o.capacity_, 0)) {}
  TextBuffer& operator=(TextBuffer&& o) noexcept {
    if (this != &o) {
      Release();
      data_ = std::exchange(o.data_, nullptr);
      size_ = std::exchange(o.size_, 0);
      capacity_ = std::exchange(o.capacity_, 0);
    }
    return *this;
  }
  TextBuffer(const TextBuffer&) = delete;
  TextBuffer& operator=(const TextBuffer&) = delete;
  ~TextBuffer() { Release(); }

  // Where at least `n` more bytes may be written; SetEnd then says where they end.
  char* Room(size_t n) {
    if (capacity_ - size_ < n) Grow(std::max(size_ + n, capacity_ + capacity_ / 2));
    return data_ + size_;
  }
  void SetEnd(const char* end) { size_ = static_cast<size_t>(end - data_); }
  void Append(std::string_view text) {
    if (text.empty()) return;
    std::memcpy(Room(text.size()), text.data(), text.size());
    size_ += text.size();
  }

  std::string_view view() const { return {data_, size_}; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

 private:
  void Grow(size_t capacity) {
    char* data = static_cast<char*>(AllocateBig(capacity));
    if (size_ > 0) std::memcpy(data, data_, size_);
    Release();
    data_ = data;
    capacity_ = capacity;
  }
  void Release() {
    if (data_) FreeBig(data_, capacity_);
    data_ = nullptr;
    capacity_ = 0;
  }

  char* data_ = nullptr;
  size_t size_ = 0, capacity_ = 0;
};

}  // namespace penrelief
