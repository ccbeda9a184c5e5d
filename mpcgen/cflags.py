"""The strict C flags every build of generated code and of the runtime uses (one source:
`mpcgen.build` compiles with them, `mpcgen.codegen` writes them into each folder's
Makefile and CMakeLists.txt, the Makefiles read them through `python -m mpcgen.build
--print-cflags`)."""

STRICT_CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion")
