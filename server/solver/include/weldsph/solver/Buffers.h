// Device arrays owned through a backend, and ping-pong pairs for fields that the sort reorders.
#pragma once
#include <cstddef>
#include <utility>

namespace weldsph {

template <class B, class T>
class Buffer {
 public:
  Buffer() = default;
  Buffer(B* be, size_t n) : be_(be), n_(n) { p_ = static_cast<T*>(be->alloc_bytes(n * sizeof(T))); }
  ~Buffer() { release(); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& o) noexcept { swap(o); }
  Buffer& operator=(Buffer&& o) noexcept {
    if (this != &o) {
      release();
      swap(o);
    }
    return *this;
  }
  T* get() const { return p_; }
  size_t size() const { return n_; }
  bool empty() const { return p_ == nullptr; }

 private:
  void release() {
    if (p_ && be_) be_->free_bytes(p_);
    p_ = nullptr;
    n_ = 0;
  }
  void swap(Buffer& o) {
    std::swap(be_, o.be_);
    std::swap(p_, o.p_);
    std::swap(n_, o.n_);
  }
  B* be_ = nullptr;
  T* p_ = nullptr;
  size_t n_ = 0;
};

// Two buffers; the sort gathers cur -> alt and flips, so nothing is copied back.
template <class B, class T>
class PingPong {
 public:
  PingPong() = default;
  PingPong(B* be, size_t n) : a_(be, n), b_(be, n) {}
  T* cur() const { return flip_ ? b_.get() : a_.get(); }
  T* alt() const { return flip_ ? a_.get() : b_.get(); }
  void flip() { flip_ = !flip_; }
  bool empty() const { return a_.empty(); }

 private:
  Buffer<B, T> a_, b_;
  bool flip_ = false;
};

}  // namespace weldsph
