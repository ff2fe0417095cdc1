# With MESHZIPPER_SANITIZE=ON every target is built with AddressSanitizer and UBSan, and UBSan
# findings abort so that a test fails on them. float-cast-overflow is named on its own: GCC's
# "undefined" group leaves it out (clang's includes it), and a double from a file that no integer
# type holds is exactly what a reader must not cast.
if(MESHZIPPER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                      -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
