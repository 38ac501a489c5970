# glTF 2.0 import: tinygltf parses the JSON; everything that reads buffers (accessors, sparse
# accessors, images) is range-checked here, then animation, morph targets and skins are baked.
coddyac_cooker_library(coddyac_import_gltf
  SOURCES
    gltf_loader.cpp
    accessor_reader.cpp
    keyframe_sampler.cpp
    scene_graph.cpp
    primitive_geometry.cpp
    gltf_materials.cpp
    gltf_import.cpp
  DEPS TinyGLTF::TinyGLTF)
# result.h lives in the runtime's public include folder (header only: no runtime library needed).
target_include_directories(coddyac_import_gltf PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/include>)
