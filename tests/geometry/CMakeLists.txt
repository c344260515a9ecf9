# Tests of mpm_geometry, one binary per source file of server/geometry.
foreach(name boundary_caps mesh_distance mesh_header_check mesh_loader obj_vertices sampling tri_mesh
             triangle_bvh winding_number)
  mpm_add_test(${name}_test ${name}_test.cc mpm_geometry)
endforeach()
