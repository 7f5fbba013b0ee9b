# IMPACTFIT_SANITIZE="address;undefined" instruments everything built here.
if(IMPACTFIT_SANITIZE)
  set(_san "")
  foreach(s IN LISTS IMPACTFIT_SANITIZE)
    list(APPEND _san "-fsanitize=${s}")
  endforeach()
  add_compile_options(${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(${_san})
endif()
