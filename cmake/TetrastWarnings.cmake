# tetrast_warnings: the project's warning set; errors with TETRAST_WERROR=ON.
# Numerics: contraction off everywhere, never fast-math (docs/pipeline.md conventions).
add_library(tetrast_warnings INTERFACE)
target_compile_options(tetrast_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wimplicit-fallthrough
  $<$<BOOL:${TETRAST_WERROR}>:-Werror>)
add_compile_options(-ffp-contract=off -fno-fast-math)
if(CMAKE_CXX_FLAGS MATCHES "fast-math")
  message(FATAL_ERROR "tetrast must not be built with -ffast-math")
endif()
