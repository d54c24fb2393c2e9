// The triangle records of a tree built with BuildOptions::defer_records, made from its mesh while
// the file is written (format's TriangleSource), so that they are never held whole.
#pragma once

#include "builder/triangle_soup.h"
#include "format/kdt_file.h"

namespace kdt::builder {

// The records of DATA (built from SOUP with defer_records), made a chunk at a time in parallel on
// at most THREADS threads (0: all cores, as BuildOptions::threads), the same bits as build_tree
// would have stored. SOUP and DATA must outlive the source.
format::TriangleSource record_source(const TriangleSoup& soup, const format::TreeData& data, int threads = 0);

}  // namespace kdt::builder
