# Volume readers (raw, NRRD, NIfTI-1, MetaImage, HDF5, TIFF stacks, Zarr, DICOM). The octree
# database is db/.
file(GLOB SVX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_io STATIC ${SVX_IO_SOURCES})
target_link_libraries(svx_io
  PUBLIC svx_core
  PRIVATE svx_warnings svx_hdf5 TIFF::TIFF PkgConfig::BLOSC svx_gdcm ZLIB::ZLIB nlohmann_json::nlohmann_json
          tomlplusplus::tomlplusplus)
