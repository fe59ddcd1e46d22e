// sort::SorterCache — sorters kept across frames (sort/sorter.h). The key is the exact
// content the sorters read (positions, tets, topology neighbours and boundary faces, the
// convex flag), compared element for element: a lookup costs one pass over ~40 bytes per tet,
// much less than building an mpvonc graph (face planes, topology and CSR lists per tet).
#include <algorithm>
#include <array>
#include <cstring>
#include <list>
#include <mutex>
#include <type_traits>

#include "sort/sorter.h"

namespace tetrast::sort {

struct SorterLease::Impl {
    std::mutex m;  // held by the lease using the sorter
    Method method;
    SortOptions options;
    std::vector<double> x, y, z;
    std::vector<Tet> tets;
    std::vector<std::array<uint32_t, 4>> neighbor;
    std::vector<BoundaryFace> boundary;
    bool convex = false;
    std::unique_ptr<Sorter> sorter;  // null until built (under m)
};

namespace {

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    static_assert(std::has_unique_object_representations_v<T>);
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Doubles by bit pattern (−0 and +0 differ, so a mesh differing only there is rebuilt).
bool sameDoubles(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool sameOptions(const SortOptions& a, const SortOptions& b) {
    return a.cutCandidates == b.cutCandidates && a.seed == b.seed &&
           a.snapRelative == b.snapRelative && a.container == b.container &&
           a.trueHull == b.trueHull && a.exteriorCuts == b.exteriorCuts &&
           a.mergeAuxCells == b.mergeAuxCells && a.concavityCuts == b.concavityCuts &&
           a.minContactRelative == b.minContactRelative;
}

bool matches(const SorterLease::Impl& e, Method method, const TetMesh& mesh,
             const MeshTopology& topo, const SortOptions& opt) {
    if (e.method != method || !sameOptions(e.options, opt) || e.convex != topo.convex ||
        e.boundary.size() != topo.boundary.size())
        return false;
    if (!sameBytes(e.tets, mesh.tets) || !sameBytes(e.neighbor, topo.neighbor) ||
        !sameDoubles(e.x, mesh.x) || !sameDoubles(e.y, mesh.y) || !sameDoubles(e.z, mesh.z))
        return false;
    for (size_t i = 0; i < e.boundary.size(); ++i)  // padded struct: field by field
        if (e.boundary[i].tet != topo.boundary[i].tet ||
            e.boundary[i].face != topo.boundary[i].face)
            return false;
    return true;
}

}  // namespace

struct SorterCache::State {
    mutable std::mutex mutex;
    std::list<std::shared_ptr<SorterLease::Impl>> entries;  // most recently used first
    size_t hits = 0, misses = 0;
};

SorterCache::SorterCache(size_t capacity)
    : capacity_(capacity < 1 ? 1 : capacity), state_(std::make_unique<State>()) {}
SorterCache::~SorterCache() = default;

SorterLease::SorterLease(std::shared_ptr<Impl> impl, Sorter* s, bool built)
    : impl_(std::move(impl)), sorter_(s), built_(built) {}
SorterLease::SorterLease(SorterLease&& o) noexcept
    : impl_(std::move(o.impl_)), sorter_(o.sorter_), built_(o.built_) {
    o.sorter_ = nullptr;
}
SorterLease& SorterLease::operator=(SorterLease&& o) noexcept {
    if (this != &o) {
        if (impl_) impl_->m.unlock();
        impl_ = std::move(o.impl_);
        sorter_ = o.sorter_;
        built_ = o.built_;
        o.sorter_ = nullptr;
    }
    return *this;
}
SorterLease::~SorterLease() {
    if (impl_) impl_->m.unlock();
}

SorterLease SorterCache::lease(Method method, const TetMesh& mesh, const MeshTopology& topo,
                               const SortOptions& options) {
    State& st = *state_;
    std::shared_ptr<SorterLease::Impl> e;
    {
        std::lock_guard lock(st.mutex);
        for (auto it = st.entries.begin(); it != st.entries.end(); ++it)
            if (matches(**it, method, mesh, topo, options)) {
                e = *it;
                st.entries.splice(st.entries.begin(), st.entries, it);
                ++st.hits;
                break;
            }
        if (!e) {
            ++st.misses;
            e = std::make_shared<SorterLease::Impl>();
            e->method = method;
            e->options = options;
            e->x = mesh.x;
            e->y = mesh.y;
            e->z = mesh.z;
            e->tets = mesh.tets;
            e->neighbor = topo.neighbor;
            e->boundary = topo.boundary;
            e->convex = topo.convex;
            st.entries.push_front(e);
            if (st.entries.size() > capacity_) st.entries.pop_back();
        }
    }
    e->m.lock();  // waits while another render sorts with (or builds) this sorter
    std::unique_lock held(e->m, std::adopt_lock);
    bool built = false;
    if (!e->sorter) {
        try {
            e->sorter = makeSorter(method, mesh, topo, options);
        } catch (...) {
            std::lock_guard lock(st.mutex);
            st.entries.remove(e);  // no dead entries for inputs makeSorter refuses
            throw;
        }
        built = true;
    }
    Sorter* s = e->sorter.get();
    held.release();  // the lease unlocks
    return SorterLease(std::move(e), s, built);
}

size_t SorterCache::size() const {
    std::lock_guard lock(state_->mutex);
    return state_->entries.size();
}

size_t SorterCache::hits() const {
    std::lock_guard lock(state_->mutex);
    return state_->hits;
}

size_t SorterCache::misses() const {
    std::lock_guard lock(state_->mutex);
    return state_->misses;
}

void SorterCache::clear() {
    std::lock_guard lock(state_->mutex);
    state_->entries.clear();  // leases in use keep their entry alive
}

}  // namespace tetrast::sort
