/* The one header bindgen reads: Embree 4's C API. build.rs points the include path at the
 * headers it found (EMBREE_DIR, pkg-config embree4, or the local .embree/ prefix). */
#include <embree4/rtcore.h>
