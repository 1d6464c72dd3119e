# Volume readers (raw, NRRD, NIfTI-1, MetaImage, HDF5, TIFF stacks, Zarr, DICOM) and the Berkeley DB octree database.
file(GLOB SVX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_io STATIC ${SVX_IO_SOURCES})
target_link_libraries(svx_io
  PUBLIC svx_core nlohmann_json::nlohmann_json
  PRIVATE svx_warnings svx_hdf5 TIFF::TIFF PkgConfig::BLOSC svx_gdcm LZO::LZO BerkeleyDB::CXX ZLIB::ZLIB tomlplusplus::tomlplusplus)
