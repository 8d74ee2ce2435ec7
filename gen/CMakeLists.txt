# The generator's libraries, one folder each: gen/<library>/ holds src/ and include/thrustlut/,
# and builds exactly the target thrustlut_<library> (thrustlut::<library>). What a library may link
# and include is the table of allowed edges in docs/contributing.md, enforced by the ctest entry
# `architecture` (tests/architecture/check_architecture.py).
add_subdirectory(model)      # layouts, the allocation model, owning tables, layout hash, atomic files
add_subdirectory(solve)      # exact QP, Ipopt / NLopt node solvers, polish, table building
add_subdirectory(table_io)   # HDF5 table files
add_subdirectory(codegen)    # generated C++ and C headers
add_subdirectory(verify)     # table check and accuracy against the exact solver
