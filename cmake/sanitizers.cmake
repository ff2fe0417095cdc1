# With MESHZIPPER_SANITIZE=ON every target is built with AddressSanitizer and UBSan, and UBSan
# findings abort so that a test fails on them.
if(MESHZIPPER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
