#pragma once
// Transparent huge pages for the large arrays that a start-up fills once (the RGB cache's
// lattice, the table's node colours, the forward map's colour array): each first touch of a
// 4 KiB page is a fault, and on the 2-core VM the faults of one colour's ~50 MB were a fifth of
// its run; a 2 MiB page takes one fault for 512. One colour through the CLI: 0.26 -> 0.22 s
// median (tools/bench/cli_startup_tool; the same RSS: the arrays are touched in full).
//
// advise_huge_pages asks the kernel (madvise MADV_HUGEPAGE) to back the 2 MiB-aligned interior
// of [p, p + bytes) with huge pages where transparent huge pages are enabled as "madvise" or
// "always"; it only helps memory not yet touched, changes no value, and does nothing elsewhere
// (other systems, "never", a range under 2 MiB). With the usual defrag setting ("madvise") the
// kernel may compact memory for such a fault, else it falls back to 4 KiB pages. Thread-safe
// (a system call).
#include <cstddef>
#include <vector>

namespace skinspace {

void advise_huge_pages(void* p, size_t bytes);

// v.resize(n) on fresh memory advised for huge pages first (reserve, advise, then the value-
// initialising resize touches it). For a v that already holds that capacity it is a resize.
template <class T>
void resize_on_huge_pages(std::vector<T>& v, size_t n) {
    if (v.capacity() < n) {
        v.reserve(n);
        advise_huge_pages(v.data(), n * sizeof(T));
    }
    v.resize(n);
}

}  // namespace skinspace
