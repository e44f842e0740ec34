# Interface targets carrying the project's compiler policy. Only stemcut's own
# targets link them; dependencies are compiled with their own flags.

add_library(stemcut_warnings INTERFACE)
add_library(stemcut::warnings ALIAS stemcut_warnings)
target_compile_options(
  stemcut_warnings
  INTERFACE -Wall
            -Wextra
            -Wpedantic
            -Wshadow
            -Wnon-virtual-dtor
            -Wold-style-cast
            -Wcast-align
            -Woverloaded-virtual
            -Wdouble-promotion
            -Wformat=2
            -Wimplicit-fallthrough
            -Wmisleading-indentation
            # GCC 12 reports false positives inside the standard library at
            # -O2/-O3: -Wrestrict in std::string concatenation (GCC bug 105329)
            # and -Wmaybe-uninitialized in std::variant/std::optional copies
            # (GCC bug 107919). Both are fixed in GCC 13.
            $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict
            -Wno-maybe-uninitialized>
            $<$<BOOL:${STEMCUT_WARNINGS_AS_ERRORS}>:-Werror>)

# Math functions never report through errno in stemcut, so the compiler may
# treat them as pure and hoist loop-invariant calls out of residual loops.
target_compile_options(stemcut_warnings INTERFACE -fno-math-errno)

add_library(stemcut_sanitizers INTERFACE)
add_library(stemcut::sanitizers ALIAS stemcut_sanitizers)
if(STEMCUT_SANITIZE)
  target_compile_options(stemcut_sanitizers INTERFACE -fsanitize=address,undefined
                                                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(stemcut_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
