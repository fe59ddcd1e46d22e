// LruCache — a bounded, thread-safe cache of shared, immutable values with least-recently-used
// eviction. It is the one implementation behind the caches a tetra::RenderContext owns
// (pre-integration tables, their textures, vertex data, assembled programs, minimum textures):
// each had its own mutex, list and eviction rule before, one of them unbounded.
//
// Keys are compared with Eq (linear search: capacities are a handful of entries, and several
// keys are large byte strings whose comparison is the exactness guarantee — no hash collision
// can return a wrong table). A miss builds the value outside the lock, so a long build does not
// stall renders that hit other entries; two callers missing the same key at once both build,
// the first one stored wins, and both receive the stored value (the builds are deterministic,
// so the two results are the same).
#pragma once

#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <utility>

namespace tetrast {

struct CacheCounters {
    size_t size = 0, capacity = 0;
    size_t hits = 0, misses = 0, evictions = 0;
};

template <class Key, class Value, class Eq = std::equal_to<Key>>
class LruCache {
  public:
    using Ptr = std::shared_ptr<const Value>;

    explicit LruCache(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
    LruCache(const LruCache&) = delete;
    LruCache& operator=(const LruCache&) = delete;

    // The value stored for `key`, built by `build()` (returning Value or Ptr) on a miss.
    template <class Build>
    Ptr getOrBuild(const Key& key, Build&& build) {
        {
            std::lock_guard lock(m_);
            if (Ptr hit = findLocked(key)) {
                ++counters_.hits;
                return hit;
            }
            ++counters_.misses;
        }
        Ptr built = toPtr(build());
        std::lock_guard lock(m_);
        if (Ptr raced = findLocked(key)) return raced;
        entries_.emplace_front(key, std::move(built));
        while (entries_.size() > capacity_) {
            entries_.pop_back();
            ++counters_.evictions;
        }
        return entries_.front().second;
    }

    // The stored value, or null (a hit moves it to the front; a miss is not counted).
    Ptr find(const Key& key) {
        std::lock_guard lock(m_);
        return findLocked(key);
    }

    size_t size() const {
        std::lock_guard lock(m_);
        return entries_.size();
    }
    size_t capacity() const { return capacity_; }
    CacheCounters counters() const {
        std::lock_guard lock(m_);
        CacheCounters c = counters_;
        c.size = entries_.size();
        c.capacity = capacity_;
        return c;
    }
    void clear() {
        std::lock_guard lock(m_);
        entries_.clear();
    }

  private:
    Ptr findLocked(const Key& key) {
        for (auto it = entries_.begin(); it != entries_.end(); ++it)
            if (Eq{}(it->first, key)) {
                entries_.splice(entries_.begin(), entries_, it);
                return entries_.front().second;
            }
        return nullptr;
    }
    static Ptr toPtr(Ptr p) { return p; }
    static Ptr toPtr(std::shared_ptr<Value> p) { return p; }
    static Ptr toPtr(Value&& v) { return std::make_shared<const Value>(std::move(v)); }

    mutable std::mutex m_;
    size_t capacity_;
    std::list<std::pair<Key, Ptr>> entries_;  // most recently used first
    CacheCounters counters_;
};

}  // namespace tetrast
