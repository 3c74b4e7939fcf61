// Transparent huge pages and allocator settings for the program's heap (see huge_pages.cpp).
#pragma once

#include <cstddef>

namespace isoremesh::cli {

//! On Linux with glibc: if glibc's malloc was not told about transparent huge pages
//! (GLIBC_TUNABLES without glibc.malloc.hugetlb), re-executes the program with
//! glibc.malloc.hugetlb=1 added; returns only if it does not (already set, turned off with
//! ISOREMESH_HUGE_PAGES=0, huge pages disabled, under Valgrind or a sanitizer, or exec failed).
void use_huge_pages(char** argv);

//! With glibc: keeps freed blocks below 32 MiB in the heap for reuse instead of returning them to
//! the system (mmap threshold 32 MiB, trim threshold 64 MiB), so that each stage's arrays reuse
//! the pages of the last one's instead of faulting in fresh ones. Only timing changes.
void tune_allocator();

//! With glibc on Linux: grows the heap by `bytes` (at least 2 MiB, at most 1 GiB; otherwise nothing
//! happens, and ISOREMESH_PREFAULT=0 turns it off) and faults the new pages in on a detached background
//! thread of the lowest priority, so that the allocations that follow find them present. The thread only asks
//! the kernel to fault the pages in and never touches the program's memory itself. Only timing and resident
//! memory change.
void prefault_heap(std::size_t bytes);

//! Stops prefault_heap's thread before its next 2 MiB (from any thread).
void stop_prefault();

}  // namespace isoremesh::cli
