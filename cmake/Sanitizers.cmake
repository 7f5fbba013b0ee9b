# IMPACTFIT_SANITIZE="address;undefined" instruments everything built here.
if(IMPACTFIT_SANITIZE)
  set(_san "")
  foreach(s IN LISTS IMPACTFIT_SANITIZE)
    list(APPEND _san "-fsanitize=${s}")
  endforeach()
  add_compile_options(${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(${_san})
  # Eigen stops trusting malloc's 16-byte alignment under ASan
  # (Eigen/src/Core/util/Memory.h tests __SANITIZE_ADDRESS__) and switches to
  # its own aligned_malloc, while the system libceres (built without ASan)
  # uses plain malloc/free: Eigen buffers that cross the boundary (e.g.
  # ceres::GradientChecker::ProbeResults, ceres::Covariance) would then be
  # freed by the wrong function. ASan's malloc is 16-byte aligned on x86-64,
  # so restore Eigen's default.
  if("address" IN_LIST IMPACTFIT_SANITIZE)
    add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
# GCC 12 reports false -Wmaybe-uninitialized positives inside libstdc++
# (std::function in <regex>) when the sanitizers instrument the code.
if(IMPACTFIT_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized)
endif()
