foreach(name bspline_weights collider constitutive corotated_lanes grid_update hencky_lanes lane_math layer_queue neo_hookean plasticine polar3 sand solver sparse_grid svd3 svd3_lanes transfer validation)
  mpm_add_test(${name}_test ${name}_test.cc mpm_core)
endforeach()
