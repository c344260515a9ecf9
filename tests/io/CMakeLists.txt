# Tests of mpm_io, one binary per source file of server/io.
foreach(name mesh_header_check mesh_loader obj_vertices sampling tri_mesh winding_number)
  mpm_add_test(${name}_test ${name}_test.cc mpm_io)
endforeach()
