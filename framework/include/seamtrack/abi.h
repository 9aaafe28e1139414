/* seamtrack plugin ABI: the one door of every plugin library.
 *
 * A plugin library exports exactly one symbol, `seamtrack_plugin_descriptor`, an `extern "C"`
 * function returning a pointer to a static, immutable descriptor. Before dlopen, the host reads the
 * versions from the library's ELF note (below) and the libseamtrack soname it needs; after
 * dlopen(RTLD_NOW | RTLD_LOCAL) it calls the descriptor function and checks, before any other
 * plugin code runs:
 *   - struct_size covers the frozen prefix, then abi_version == SEAMTRACK_ABI_VERSION (breaking
 *     changes bump this), then struct_size covers this ABI's whole descriptor,
 *   - api_version <= the host's SEAMTRACK_API_VERSION (additions bump this; a plugin built
 *     against a newer API may call what this host lacks),
 *   - stdlib_tag equal to the host's (the instance interfaces are C++ classes),
 *   - a known kind and a name without path characters.
 * This header is plain C so that the layout is unambiguous; fields are only ever appended.
 * Plugin authors do not fill it by hand: SEAMTRACK_PLUGIN() in <seamtrack/plugin.hpp> does.
 */
#pragma once

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Breaking layout or semantic change of anything crossing the boundary. */
#define SEAMTRACK_ABI_VERSION 1u
/* Backwards-compatible additions (new capability interfaces, appended fields). */
#define SEAMTRACK_API_VERSION 2u

#define SEAMTRACK_DESCRIPTOR_SYMBOL "seamtrack_plugin_descriptor"

#if defined(_WIN32)
#define SEAMTRACK_PLUGIN_EXPORT __declspec(dllexport)
#else
#define SEAMTRACK_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

typedef enum seamtrack_kind {
  SEAMTRACK_KIND_SENSOR = 1,
  SEAMTRACK_KIND_ROBOT_LINK = 2,
  SEAMTRACK_KIND_DETECTOR = 3,
  SEAMTRACK_KIND_OPTIMISER = 4
} seamtrack_kind;

typedef enum seamtrack_param_type {
  SEAMTRACK_PARAM_BOOL = 1,
  SEAMTRACK_PARAM_INTEGER = 2,
  SEAMTRACK_PARAM_NUMBER = 3,
  SEAMTRACK_PARAM_STRING = 4,
  SEAMTRACK_PARAM_NUMBER_LIST = 5
} seamtrack_param_type;

/* One declared parameter. Defaults and bounds are typed; the host checks manifests against them. */
typedef struct seamtrack_param_spec {
  const char* name;           /* [a-z][a-z0-9_]*, unique within the plugin */
  uint32_t type;              /* seamtrack_param_type */
  const char* unit;           /* "mm", "deg", "Hz", ... or "" when dimensionless */
  uint32_t has_default;       /* 0: the manifest must set it */
  double default_number;      /* BOOL (0/1), INTEGER (integral value) and NUMBER defaults */
  const char* default_string; /* STRING default */
  const double* default_list; /* NUMBER_LIST default */
  uint32_t default_list_size;
  double minimum;          /* inclusive bounds for INTEGER, NUMBER and every NUMBER_LIST element; */
  double maximum;          /* -HUGE_VAL / HUGE_VAL when unbounded */
  uint32_t list_size;      /* NUMBER_LIST: required element count, 0 for any */
  const char* choices;     /* STRING: allowed values separated by '|', NULL for any */
  const char* description; /* one sentence, shown by `seamtrack plugins` */
} seamtrack_param_spec;

/* Where a plugin's log lines go; the host prefixes each with the instance's manifest id. */
typedef struct seamtrack_log_sink {
  void* context;
  void (*write)(void* context, int level, const char* message, size_t length);
} seamtrack_log_sink;

typedef struct seamtrack_create_context {
  uint32_t struct_size;
  const char* instance_id; /* the manifest id, e.g. "r1" */
  seamtrack_log_sink log;
} seamtrack_create_context;

/* The first six fields (struct_size .. sdk_version) are frozen across every ABI version, so that
 * any host can name any plugin and say which SDK it was built against when refusing it. */
typedef struct seamtrack_descriptor {
  uint32_t struct_size;
  uint32_t abi_version;
  uint32_t api_version;
  uint32_t kind; /* seamtrack_kind */
  const char* name;
  const char* sdk_version; /* SDK the plugin was built against, "major.minor.patch" */
  /* --- end of the frozen prefix --- */
  const char* vendor;
  const char* plugin_version;
  const char* compiler;   /* informative, e.g. "GCC 12.2.0" */
  const char* stdlib_tag; /* must equal the host's, e.g. "libstdc++/cxx11-abi" */
  const char* description;
  const seamtrack_param_spec* params;
  uint32_t param_count;
  /* Returns a new instance (a seamtrack::Component* of the declared kind) or NULL, writing a
   * NUL-terminated reason into error (capacity bytes). Never throws. */
  void* (*create)(const seamtrack_create_context* context, char* error, size_t error_capacity);
  /* Frees an instance returned by create. Never throws. */
  void (*destroy)(void* instance);
} seamtrack_descriptor;

/* The versions again, as an ELF note (section .note.seamtrack) that SEAMTRACK_PLUGIN() emits: the
 * host reads it from the file before dlopen, so a plugin of another ABI or a newer API is refused
 * without any of its code running (not even static constructors, nor a function this host lacks).
 * A note is not a symbol: the descriptor function stays the library's only export. */
#define SEAMTRACK_NOTE_NAME "seamtrack"
#define SEAMTRACK_NOTE_TYPE 0x53540001u

typedef struct seamtrack_version_note {
  uint32_t name_size;       /* sizeof SEAMTRACK_NOTE_NAME, 10 */
  uint32_t descriptor_size; /* sizeof of the fields from abi_version on */
  uint32_t type;            /* SEAMTRACK_NOTE_TYPE */
  char name[12];            /* SEAMTRACK_NOTE_NAME, NUL-padded to a multiple of 4 */
  uint32_t abi_version;
  uint32_t api_version;
  char sdk_version[24]; /* NUL-terminated */
  char plugin_name[64]; /* NUL-terminated */
} seamtrack_version_note;

typedef const seamtrack_descriptor* (*seamtrack_descriptor_fn)(uint32_t host_abi,
                                                               uint32_t host_api);

#ifdef __cplusplus
}
#endif
