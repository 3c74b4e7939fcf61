// Transparent huge pages and allocator settings for the program's heap (see huge_pages.cpp).
#pragma once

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

}  // namespace isoremesh::cli
