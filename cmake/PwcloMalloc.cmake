# The allocator of the executables: tcmalloc (gperftools' libtcmalloc_minimal, Debian
# libgoogle-perftools-dev) where found.
#
# Provides the interface target `pwclo::malloc`, linked into the tools, benchmarks and tests (not
# into the libraries: an allocator is the program's choice, docs/network.md "Training notes").
# Why: a training step allocates and frees the same buffers every step; tcmalloc keeps freed
# buffers of every size for reuse, where glibc hands those above its largest mmap threshold
# (32 MiB) back to the kernel. Measured (about 4 % for two-rank training): docs/experiments.md,
# "Training throughput and memory". Off under the sanitizers (they bring their own allocator) and with
# -DPWCLO_WITH_TCMALLOC=OFF; without the package the build goes on with glibc's malloc.

add_library(pwclo_malloc INTERFACE)
add_library(pwclo::malloc ALIAS pwclo_malloc)
set(PWCLO_MALLOC "glibc")
if(PWCLO_WITH_TCMALLOC AND PWCLO_SANITIZE STREQUAL "")
  find_library(PWCLO_TCMALLOC_LIBRARY NAMES tcmalloc_minimal)
  if(PWCLO_TCMALLOC_LIBRARY)
    # Nothing calls into it by name: keep it against the executables' --as-needed.
    target_link_libraries(pwclo_malloc INTERFACE "-Wl,--no-as-needed" ${PWCLO_TCMALLOC_LIBRARY} "-Wl,--as-needed")
    set(PWCLO_MALLOC "tcmalloc (${PWCLO_TCMALLOC_LIBRARY})")
  else()
    message(WARNING "tcmalloc not found (Debian: libgoogle-perftools-dev, scripts/install-deps.sh): the "
                    "executables use glibc's malloc, and training runs a few per cent slower")
  endif()
endif()
message(STATUS "allocator of the executables: ${PWCLO_MALLOC}")
