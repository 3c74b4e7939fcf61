// Transparent huge pages for the program's heap (see huge_pages.cpp).
#pragma once

namespace isoremesh::cli {

//! On Linux with glibc: if glibc's malloc was not told about transparent huge pages
//! (GLIBC_TUNABLES without glibc.malloc.hugetlb), re-executes the program with
//! glibc.malloc.hugetlb=1 added; returns only if it does not (already set, turned off with
//! ISOREMESH_HUGE_PAGES=0, huge pages disabled, under Valgrind or a sanitizer, or exec failed).
void use_huge_pages(char** argv);

}  // namespace isoremesh::cli
