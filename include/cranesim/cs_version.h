/* cs_version.h - program version (layer: base) */
#ifndef CS_VERSION_H
#define CS_VERSION_H
#define CS_VERSION "0.1.0"
#endif
