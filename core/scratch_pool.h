// A free list of reusable per-frame buffers (see ScratchPool).
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace tetrast {

// Per-frame buffers reused from render to render (the renderers' arrays, the Device's draw
// scratch): fresh allocations of their size (tens of MB for Blunt Fin) cost page faults and
// zero-filling every frame. A thread-safe free list, not thread_local storage, so two users
// never share one object — neither renders on several threads nor a render that TBB starts
// on a thread while another one on it waits inside a parallel loop. LIFO, so a render loop
// keeps reusing the same, already faulted-in buffers; at most kMaxFree idle objects are kept.
template <class T, size_t MaxFree = 2>
class ScratchPool {
  public:
    static constexpr size_t kMaxFree = MaxFree;
    class Lease {
      public:
        Lease() = default;
        Lease(Lease&& o) noexcept : pool_(o.pool_), obj_(std::move(o.obj_)) {}
        Lease& operator=(Lease&& o) noexcept {
            if (this != &o) {
                giveBack();
                pool_ = o.pool_;
                obj_ = std::move(o.obj_);
            }
            return *this;
        }
        ~Lease() { giveBack(); }
        T& operator*() const { return *obj_; }
        T* operator->() const { return obj_.get(); }

      private:
        friend class ScratchPool;
        Lease(ScratchPool* p, std::unique_ptr<T> o) : pool_(p), obj_(std::move(o)) {}
        void giveBack() {
            if (obj_) pool_->release(std::move(obj_));
        }
        ScratchPool* pool_ = nullptr;
        std::unique_ptr<T> obj_;
    };
    Lease acquire() {
        std::lock_guard lock(m_);
        if (free_.empty()) return Lease(this, std::make_unique<T>());
        std::unique_ptr<T> o = std::move(free_.back());
        free_.pop_back();
        return Lease(this, std::move(o));
    }

    // Idle objects kept for the next acquire (at most kMaxFree).
    size_t idle() const {
        std::lock_guard lock(m_);
        return free_.size();
    }

  private:
    void release(std::unique_ptr<T> o) {
        std::lock_guard lock(m_);
        if (free_.size() < kMaxFree) free_.push_back(std::move(o));
    }
    mutable std::mutex m_;
    std::vector<std::unique_ptr<T>> free_;
};

}  // namespace tetrast
