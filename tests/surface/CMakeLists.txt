# Tests of mpm_surface, one binary per source file of server/surface.
foreach(name anisotropy mc_tables density_field field_resample marching_cubes taubin mesher collider_surface)
  mpm_add_test(surface_${name}_test ${name}_test.cc mpm_surface mpm_geometry)
endforeach()
