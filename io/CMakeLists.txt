# Volume readers (raw, NRRD, NIfTI-1, MetaImage, HDF5, TIFF stacks, Zarr, DICOM). The octree
# database is db/.
add_library(svx_io STATIC
  byte_source.cpp chunk_runs.cpp dense_volume_reader.cpp dicom_reader.cpp hdf5_chunk_locator.cpp hdf5_reader.cpp header_text.cpp
  inflate_index.cpp isolated_reader.cpp metaimage_reader.cpp natural_order.cpp nifti_reader.cpp nrrd_reader.cpp
  process_io.cpp raw_reader.cpp tiff_reader.cpp value_kind_guess.cpp value_mapping.cpp volume_limits.cpp
  volume_reader.cpp zarr_reader.cpp)
target_link_libraries(svx_io
  PUBLIC svx_core
  PRIVATE svx_warnings svx_hdf5 TIFF::TIFF TBB::tbb PkgConfig::BLOSC svx_gdcm ZLIB::ZLIB
          nlohmann_json::nlohmann_json
          svx_toml)
