# The octree database (docs/FORMAT.md): the Berkeley DB file, its header and payloads, the record
# codec (LZO bricks, CRC-32), the reader the renderer streams from and the writer the build commits
# with. Nothing of the volume readers of io/: svx-render links this and not svx_io.
add_library(svx_db STATIC
  database_bdb.cpp database_format.cpp database_header.cpp database_payload.cpp
  database_reader.cpp database_writer.cpp record_bytes.cpp record_codec.cpp)
target_link_libraries(svx_db
  PUBLIC svx_core nlohmann_json::nlohmann_json
  PRIVATE svx_warnings LZO::LZO BerkeleyDB::CXX ZLIB::ZLIB)
