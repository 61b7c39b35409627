// Why this exists: an OpenMP parallel region is not free even when its if()
// clause is false. libgomp then still builds a team of one thread for the
// region: it allocates the team with memalign and frees it at the end, and
// one-thread teams are never cached. That cost about 1,200 instructions per
// region. Four such regions a step were most of a two-particle step
// (docs/performance.md, "The fixed cost of a step"). parallel_region() enters
// OpenMP only when a team will really share the work. Otherwise it calls the
// body directly.
//
// Inside the body, write the loops as orphaned worksharing constructs
// (`#pragma omp for`, with their schedule and reductions, and
// `#pragma omp barrier`). In a team they divide the work as a combined
// `parallel for` would. Without one they run every iteration on the calling
// thread. Which thread computes what never changes a result in Grist, so
// both paths give the same bits. A loop that ends the body takes `nowait`:
// the region's closing barrier then completes it and its reductions, and
// the team waits once, as it does for a combined `parallel for`. Without
// `nowait` the team would wait twice per region.
#pragma once

namespace grist {

// Runs body() once on every thread of a new OpenMP team when `parallel`,
// and otherwise once, directly, on the calling thread.
template <class Body>
inline void parallel_region(bool parallel, Body&& body) {
    if (parallel) {
#pragma omp parallel
        body();
    } else {
        body();
    }
}

}  // namespace grist
