# The integration example. Built inside tsao's tree it links the tsao target directly; on its
# own (cmake -S examples/vulkan_integration) it finds an installed tsao, or, with
# -DTSAO_SOURCE_DIR=..., builds tsao as a subdirectory.
cmake_minimum_required(VERSION 3.25)
project(tsao_vulkan_integration LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT TARGET tsao::tsao)
  if(TSAO_SOURCE_DIR)
    add_subdirectory(${TSAO_SOURCE_DIR} tsao)
  else()
    find_package(tsao REQUIRED)
  endif()
endif()

add_executable(tsao_vulkan_integration main.cpp)
target_link_libraries(tsao_vulkan_integration PRIVATE tsao::tsao)
