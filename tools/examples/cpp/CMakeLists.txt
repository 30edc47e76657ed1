# A consumer of the installed skinspace package, built from outside the source tree:
#   cmake -S tools/examples/cpp -B /tmp/consumer -DCMAKE_PREFIX_PATH=<prefix> && cmake --build /tmp/consumer
cmake_minimum_required(VERSION 3.22)
project(skinspace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(skinspace 0.1 REQUIRED)

# Everything: invert colours, forward them back.
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE skinspace::skinspace)

# A reader of tables only: links the table format (core + HDF5), no Monte Carlo, OCIO or MPI.
add_executable(table_reader table_reader.cpp)
target_link_libraries(table_reader PRIVATE skinspace::table)
