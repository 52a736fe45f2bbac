# The layering of mhg, one line per library (and per program folder): its name, its folder,
# the prefix of its public headers, the mhg libraries it may use, and the third-party kinds it
# may include or link (torch, grpc, vulkan, window, openssl). docs/ARCHITECTURE.md draws it.
# A library may use only what its line names: serving never reaches training, no client
# reaches LibTorch, the server never reaches the client session. Checked at configure time
# (links, mhg_check_layers) and by the layering test (includes, CheckLayers.cmake).
set(MHG_LAYERS
  "cli|common/cli|cli||"
  "math|common/math|math||"
  "cluster|common/cluster|cluster||"
  "scene|common/scene|scene|math|"
  "hierarchy|common/hierarchy|hierarchy|math|"
  "control|common/control|control|hierarchy math|"
  "bundle|common/bundle|bundle|hierarchy scene math|"
  "imaging|common/imaging|imaging|scene math|"
  "splat|common/splat|splat|imaging scene math|"
  "synth|common/synth|synth|bundle hierarchy scene math|"
  "dataset|common/dataset|dataset|imaging scene math|"
  "proto|proto|v1||grpc"
  "wire|common/wire|wire|proto control hierarchy scene math|"
  "tls|common/tls|tls||openssl"
  "auth|common/auth|auth|tls|"
  "net|common/net|net|proto wire tls auth control hierarchy scene math|grpc"
  "render|common/render|render|splat imaging scene math|vulkan"
  "viewer|common/viewer|viewer|render net control splat imaging hierarchy scene math|vulkan"
  "networks|server/networks|networks|synth bundle hierarchy scene cli math|torch"
  "server_service|server/service|server|networks wire proto tls auth control bundle hierarchy scene cli math|grpc"
  "train|server/train|train|networks cluster splat dataset imaging bundle hierarchy scene cli math|torch"
  "server_app|server/app||server_service networks synth bundle tls auth control hierarchy scene cli math|"
  "xr_runtime|client_xr/runtime|xr_runtime|imaging math|vulkan"
  "desktop|client_desktop|desktop|viewer render net control splat imaging hierarchy scene math|vulkan window"
  "xr_client|client_xr/src||viewer render net control splat imaging hierarchy scene math|vulkan window"
  "tool_ctl|tools/ctl||net wire proto control hierarchy scene math|grpc"
  "tool_render|tools/render||net wire proto splat imaging cli hierarchy scene math|grpc"
  "tool_synth|tools/synth||synth dataset splat imaging bundle cli hierarchy scene math|"
)

# Splits one MHG_LAYERS line into <prefix>_NAME, _FOLDER, _HEADERS, _USES, _KINDS.
macro(mhg_layer_fields line prefix)
  string(REPLACE "|" ";" _f "${line}")
  list(GET _f 0 ${prefix}_NAME)
  list(GET _f 1 ${prefix}_FOLDER)
  list(GET _f 2 ${prefix}_HEADERS)
  list(GET _f 3 _uses)
  list(GET _f 4 _kinds)
  string(REPLACE " " ";" ${prefix}_USES "${_uses}")
  string(REPLACE " " ";" ${prefix}_KINDS "${_kinds}")
endmacro()

# Fails the configuration when a library links an mhg library or a third-party kind its line
# does not allow.
function(mhg_check_layers)
  set(known "")
  foreach(line IN LISTS MHG_LAYERS)
    mhg_layer_fields("${line}" L)
    list(APPEND known ${L_NAME})
  endforeach()
  foreach(line IN LISTS MHG_LAYERS)
    mhg_layer_fields("${line}" L)
    if(NOT TARGET mhg_${L_NAME})
      continue()
    endif()
    get_target_property(links mhg_${L_NAME} LINK_LIBRARIES)
    foreach(lib IN LISTS links)
      string(REGEX REPLACE "^(mhg::|mhg_)" "" dep "${lib}")
      if(NOT dep STREQUAL lib AND dep IN_LIST known AND NOT dep IN_LIST L_USES)
        message(FATAL_ERROR "layering: mhg_${L_NAME} links mhg::${dep}, which cmake/MhgLayers.cmake does not allow")
      endif()
      if(lib MATCHES "^(torch|torch_library|c10|torch_cpu)$" AND NOT "torch" IN_LIST L_KINDS)
        message(FATAL_ERROR "layering: mhg_${L_NAME} links LibTorch (${lib}), which cmake/MhgLayers.cmake does not allow")
      endif()
      if(lib MATCHES "^gRPC::" AND NOT "grpc" IN_LIST L_KINDS)
        message(FATAL_ERROR "layering: mhg_${L_NAME} links gRPC (${lib}), which cmake/MhgLayers.cmake does not allow")
      endif()
      if(lib MATCHES "^OpenSSL::" AND NOT "openssl" IN_LIST L_KINDS)
        message(FATAL_ERROR "layering: mhg_${L_NAME} links OpenSSL (${lib}), which cmake/MhgLayers.cmake does not allow")
      endif()
    endforeach()
  endforeach()
endfunction()
