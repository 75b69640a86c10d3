//! The one module that touches Embree 4's C API: a small safe wrapper over the bindgen
//! bindings (device, scene, triangle geometry, instances, commit, single rays and 4/8/16-wide
//! packets, and filter callbacks passed with a query). Every handle is released on drop;
//! Embree's error callback is collected per device and turned into `Result`s. Nothing outside
//! this module uses `unsafe`.

use glam::Vec3;
use std::ffi::{c_char, c_void, CStr, CString};
use std::marker::PhantomData;
use std::ptr;
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::{Arc, Mutex};

#[allow(
    non_upper_case_globals,
    non_camel_case_types,
    non_snake_case,
    dead_code,
    missing_docs,
    clippy::all
)]
mod sys {
    include!(concat!(env!("OUT_DIR"), "/embree_bindings.rs"));
}

pub use sys::{RTCHit, RTCRay, RTCRayHit};

/// Embree's "no geometry" id (`RTC_INVALID_GEOMETRY_ID`, a macro bindgen does not export).
pub const INVALID_GEOMETRY_ID: u32 = u32::MAX;

/// An error reported by Embree (through its error callback or a null handle).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EmbreeError(pub String);

impl std::fmt::Display for EmbreeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Embree: {}", self.0)
    }
}

impl std::error::Error for EmbreeError {}

type Result<T> = std::result::Result<T, EmbreeError>;

/// Messages collected by the error callback until the next [`DeviceInner::check`].
#[derive(Default)]
struct ErrorSink {
    messages: Mutex<Vec<String>>,
    /// Bytes Embree holds now and at most, from its memory monitor callback.
    memory_now: AtomicI64,
    memory_peak: AtomicI64,
}

unsafe extern "C" fn memory_callback(user: *mut c_void, bytes: isize, _post: bool) -> bool {
    if !user.is_null() {
        // SAFETY: `user` is the device's sink, which outlives the callback's registration.
        let sink = unsafe { &*(user as *const ErrorSink) };
        let now = sink.memory_now.fetch_add(bytes as i64, Ordering::Relaxed) + bytes as i64;
        sink.memory_peak.fetch_max(now, Ordering::Relaxed);
    }
    true
}

/// Memory Embree allocated on a device (its BVHs, copied buffers and build scratch).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceMemory {
    /// Bytes held now.
    pub current: u64,
    /// Most bytes held at once so far (build scratch included).
    pub peak: u64,
}

unsafe extern "C" fn error_callback(user: *mut c_void, code: sys::RTCError, text: *const c_char) {
    if user.is_null() {
        return;
    }
    // SAFETY: `user` is the `ErrorSink` boxed inside the `DeviceInner` that registered this
    // callback; the device (and so the callback) never outlives it.
    let sink = unsafe { &*(user as *const ErrorSink) };
    let message = if text.is_null() {
        String::from("(no message)")
    } else {
        // SAFETY: Embree passes a NUL-terminated string valid for the call.
        unsafe { CStr::from_ptr(text) }.to_string_lossy().into_owned()
    };
    if let Ok(mut list) = sink.messages.lock() {
        list.push(format!("{message} (code {code})"));
    }
}

struct DeviceInner {
    raw: sys::RTCDevice,
    // Boxed so its address is stable for the callback's user pointer.
    sink: Box<ErrorSink>,
}

// SAFETY: Embree devices are thread-safe; the sink is behind a Mutex.
unsafe impl Send for DeviceInner {}
unsafe impl Sync for DeviceInner {}

impl DeviceInner {
    /// Returns the errors Embree reported since the last check, if any.
    fn check(&self, what: &str) -> Result<()> {
        // SAFETY: valid device handle.
        let code = unsafe { sys::rtcGetDeviceError(self.raw) };
        let mut messages = self
            .sink
            .messages
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default();
        if code != sys::RTC_ERROR_NONE && messages.is_empty() {
            messages.push(format!("error code {code}"));
        }
        if messages.is_empty() {
            Ok(())
        } else {
            Err(EmbreeError(format!("{what}: {}", messages.join("; "))))
        }
    }
}

impl Drop for DeviceInner {
    fn drop(&mut self) {
        // SAFETY: we own one reference to the device; objects created from it hold their own.
        unsafe {
            sys::rtcSetDeviceErrorFunction(self.raw, None, ptr::null_mut());
            sys::rtcSetDeviceMemoryMonitorFunction(self.raw, None, ptr::null_mut());
            sys::rtcReleaseDevice(self.raw);
        }
    }
}

/// An Embree device: the context every scene and geometry is created in.
#[derive(Clone)]
pub struct Device {
    inner: Arc<DeviceInner>,
}

impl Device {
    /// Creates a device with an Embree configuration string (e.g. `"threads=2"`, or `""`).
    pub fn new(config: &str) -> Result<Device> {
        let config = CString::new(config).map_err(|_| EmbreeError("config has a NUL byte".into()))?;
        // SAFETY: config is a valid C string for the call.
        let raw = unsafe { sys::rtcNewDevice(config.as_ptr()) };
        if raw.is_null() {
            // SAFETY: a null device is allowed here and reports the creation error.
            let code = unsafe { sys::rtcGetDeviceError(ptr::null_mut()) };
            return Err(EmbreeError(format!("rtcNewDevice failed (error code {code})")));
        }
        let sink = Box::new(ErrorSink::default());
        // SAFETY: the sink lives as long as the device wrapper, which unregisters it on drop.
        unsafe {
            let user = &*sink as *const ErrorSink as *mut c_void;
            sys::rtcSetDeviceErrorFunction(raw, Some(error_callback), user);
            sys::rtcSetDeviceMemoryMonitorFunction(raw, Some(memory_callback), user);
        }
        let device = Device {
            inner: Arc::new(DeviceInner { raw, sink }),
        };
        let (major, _, _) = device.version();
        if major != 4 {
            return Err(EmbreeError(format!(
                "the loaded Embree library is version {}, rayme needs 4.x",
                device.version_string()
            )));
        }
        Ok(device)
    }

    /// The runtime library's version as (major, minor, patch).
    pub fn version(&self) -> (u32, u32, u32) {
        let prop = |p| {
            // SAFETY: valid device, read-only property query.
            unsafe { sys::rtcGetDeviceProperty(self.inner.raw, p) as u32 }
        };
        (
            prop(sys::RTC_DEVICE_PROPERTY_VERSION_MAJOR),
            prop(sys::RTC_DEVICE_PROPERTY_VERSION_MINOR),
            prop(sys::RTC_DEVICE_PROPERTY_VERSION_PATCH),
        )
    }

    /// What Embree has allocated on this device.
    pub fn memory(&self) -> DeviceMemory {
        let sink = &self.inner.sink;
        DeviceMemory {
            current: sink.memory_now.load(Ordering::Relaxed).max(0) as u64,
            peak: sink.memory_peak.load(Ordering::Relaxed).max(0) as u64,
        }
    }

    /// The widest ray packet this device traces natively on this CPU (16 with AVX-512, 8 with
    /// AVX2, 4 with SSE): wider packets are split by Embree into narrower traversals, which
    /// costs time and gains nothing.
    pub fn native_packet_width(&self) -> PacketWidth {
        let native = |p| {
            // SAFETY: valid device, read-only property query.
            unsafe { sys::rtcGetDeviceProperty(self.inner.raw, p) != 0 }
        };
        if native(sys::RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) {
            PacketWidth::Sixteen
        } else if native(sys::RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) {
            PacketWidth::Eight
        } else {
            PacketWidth::Four
        }
    }

    /// The runtime library's version as "major.minor.patch".
    pub fn version_string(&self) -> String {
        let (a, b, c) = self.version();
        format!("{a}.{b}.{c}")
    }
}

/// BVH build quality of a scene (`RTC_BUILD_QUALITY_*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildQuality {
    /// Fast build, slower traversal.
    Low,
    /// Embree's default.
    Medium,
    /// Slow build (spatial splits), fastest traversal.
    High,
}

impl BuildQuality {
    fn raw(self) -> sys::RTCBuildQuality {
        match self {
            BuildQuality::Low => sys::RTC_BUILD_QUALITY_LOW,
            BuildQuality::Medium => sys::RTC_BUILD_QUALITY_MEDIUM,
            BuildQuality::High => sys::RTC_BUILD_QUALITY_HIGH,
        }
    }
}

/// A scene being filled with geometry; [`SceneBuilder::commit`] turns it into a [`Scene`].
/// Geometry attached with [`SceneBuilder::attach_shared_triangles`] is read where it lies, so
/// the builder and its scene borrow it for `'s`.
pub struct SceneBuilder<'s> {
    raw: sys::RTCScene,
    device: Device,
    children: Vec<Arc<Scene<'s>>>,
    flags: sys::RTCSceneFlags,
    /// The scene's build quality, also given to each geometry: at `Low` Embree builds a BVH per
    /// geometry at the geometry's own quality (Medium unless set) under a top-level one.
    quality: BuildQuality,
    /// Whether a geometry of this scene or of an instanced child consults query filters.
    filtered: bool,
    shared: PhantomData<&'s ()>,
}

/// How a scene is built beyond its BVH quality.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneFlags {
    /// `RTC_SCENE_FLAG_ROBUST`: watertight triangle tests.
    pub robust: bool,
    /// `RTC_SCENE_FLAG_COMPACT`: leaves index the vertex buffers instead of copying the
    /// triangles' corners: less memory, slower rays.
    pub compact: bool,
}

impl<'s> SceneBuilder<'s> {
    /// Creates an empty scene on `device`.
    pub fn new(device: &Device, quality: BuildQuality, scene_flags: SceneFlags) -> Result<SceneBuilder<'s>> {
        // SAFETY: valid device.
        let raw = unsafe { sys::rtcNewScene(device.inner.raw) };
        if raw.is_null() {
            return Err(device
                .inner
                .check("rtcNewScene")
                .err()
                .unwrap_or(EmbreeError("rtcNewScene returned null".into())));
        }
        let mut flags = sys::RTC_SCENE_FLAG_NONE;
        if scene_flags.robust {
            flags |= sys::RTC_SCENE_FLAG_ROBUST;
        }
        if scene_flags.compact {
            flags |= sys::RTC_SCENE_FLAG_COMPACT;
        }
        // SAFETY: valid scene handle.
        unsafe { sys::rtcSetSceneBuildQuality(raw, quality.raw()) };
        let builder = SceneBuilder {
            raw,
            device: device.clone(),
            children: Vec::new(),
            flags,
            quality,
            filtered: false,
            shared: PhantomData,
        };
        device.inner.check("rtcNewScene")?;
        Ok(builder)
    }

    /// Attaches a triangle mesh (vertices copied into Embree-owned buffers) and returns its
    /// geometry id, which Embree hands back in hits. Ids are assigned 0, 1, 2... in call order.
    /// A `filtered` mesh shows its candidate hits to the filter of a `*_filtered` query; the
    /// others never call back.
    pub fn attach_triangles(&mut self, positions: &[[f32; 3]], triangles: &[[u32; 3]], filtered: bool) -> Result<u32> {
        check_indices(positions.len(), triangles)?;
        let n_vertices = positions.len();
        let geom = self.new_triangle_geometry()?;
        // SAFETY: valid geometry; buffers are sized by Embree for exactly the counts we copy
        // below (the vertex buffer gets one padding float so 16-byte SSE loads stay in bounds).
        unsafe {
            let vbuf = sys::rtcSetNewGeometryBuffer(
                geom,
                sys::RTC_BUFFER_TYPE_VERTEX,
                0,
                sys::RTC_FORMAT_FLOAT3,
                12,
                n_vertices + 1,
            ) as *mut [f32; 3];
            let ibuf = sys::rtcSetNewGeometryBuffer(
                geom,
                sys::RTC_BUFFER_TYPE_INDEX,
                0,
                sys::RTC_FORMAT_UINT3,
                12,
                triangles.len(),
            ) as *mut [u32; 3];
            if vbuf.is_null() || ibuf.is_null() {
                sys::rtcReleaseGeometry(geom);
                self.device.inner.check("rtcSetNewGeometryBuffer")?;
                return Err(EmbreeError("geometry buffer allocation failed".into()));
            }
            ptr::copy_nonoverlapping(positions.as_ptr(), vbuf, n_vertices);
            ptr::write(vbuf.add(n_vertices), [0.0; 3]);
            ptr::copy_nonoverlapping(triangles.as_ptr(), ibuf, triangles.len());
        }
        self.attach_geometry(geom, filtered)
    }

    /// Attaches a triangle mesh that Embree reads where it lies (`rtcSetSharedGeometryBuffer`:
    /// one copy of the data in memory), as [`SceneBuilder::attach_triangles`] otherwise. Embree
    /// reads every vertex with a 16-byte load, 4 bytes past the last one: when `positions` has
    /// no spare capacity to cover them, its vertices are copied instead.
    #[allow(clippy::ptr_arg)] // the capacity is what makes sharing sound
    pub fn attach_shared_triangles(
        &mut self,
        positions: &'s Vec<Vec3>,
        triangles: &'s [[u32; 3]],
        filtered: bool,
    ) -> Result<u32> {
        if positions.capacity() <= positions.len() {
            let copy: Vec<[f32; 3]> = positions.iter().map(|p| p.to_array()).collect();
            return self.attach_triangles(&copy, triangles, filtered);
        }
        check_indices(positions.len(), triangles)?;
        let geom = self.new_triangle_geometry()?;
        // SAFETY: valid geometry; `Vec3` is three packed f32s (12 bytes, 4-aligned) and
        // `[u32; 3]` three u32s; the allocation extends past the last vertex (spare capacity),
        // and `'s` keeps both buffers alive and unchanged for as long as the scene exists.
        unsafe {
            sys::rtcSetSharedGeometryBuffer(
                geom,
                sys::RTC_BUFFER_TYPE_VERTEX,
                0,
                sys::RTC_FORMAT_FLOAT3,
                positions.as_ptr() as *const c_void,
                0,
                std::mem::size_of::<Vec3>(),
                positions.len(),
            );
            sys::rtcSetSharedGeometryBuffer(
                geom,
                sys::RTC_BUFFER_TYPE_INDEX,
                0,
                sys::RTC_FORMAT_UINT3,
                triangles.as_ptr() as *const c_void,
                0,
                12,
                triangles.len(),
            );
        }
        if let Err(e) = self.device.inner.check("rtcSetSharedGeometryBuffer") {
            // SAFETY: we own the one reference to the unattached geometry.
            unsafe { sys::rtcReleaseGeometry(geom) };
            return Err(e);
        }
        self.attach_geometry(geom, filtered)
    }

    fn new_triangle_geometry(&self) -> Result<sys::RTCGeometry> {
        let inner = &self.device.inner;
        // SAFETY: valid device.
        let geom = unsafe { sys::rtcNewGeometry(inner.raw, sys::RTC_GEOMETRY_TYPE_TRIANGLE) };
        if geom.is_null() {
            inner.check("rtcNewGeometry")?;
            return Err(EmbreeError("rtcNewGeometry returned null".into()));
        }
        Ok(geom)
    }

    /// Commits `geom` (whose buffers are set), attaches it and returns its id.
    fn attach_geometry(&mut self, geom: sys::RTCGeometry, filtered: bool) -> Result<u32> {
        // SAFETY: valid handles; the scene takes its own reference to the geometry.
        let id = unsafe {
            sys::rtcSetGeometryEnableFilterFunctionFromArguments(geom, filtered);
            sys::rtcSetGeometryBuildQuality(geom, self.quality.raw());
            sys::rtcCommitGeometry(geom);
            let id = sys::rtcAttachGeometry(self.raw, geom);
            sys::rtcReleaseGeometry(geom);
            id
        };
        self.device.inner.check("attaching triangle geometry")?;
        self.filtered |= filtered;
        Ok(id)
    }

    /// Attaches an instance of a committed scene with an object-to-world transform given as a
    /// column-major 4x4 matrix; returns the instance's geometry id (Embree's `instID`).
    pub fn attach_instance(&mut self, child: &Arc<Scene<'s>>, object_to_world: &[f32; 16]) -> Result<u32> {
        let inner = &self.device.inner;
        // SAFETY: valid handles; the transform is read during the call; the child scene is kept
        // alive by `self.children` for as long as this scene exists.
        unsafe {
            let geom = sys::rtcNewGeometry(inner.raw, sys::RTC_GEOMETRY_TYPE_INSTANCE);
            if geom.is_null() {
                inner.check("rtcNewGeometry(instance)")?;
                return Err(EmbreeError("rtcNewGeometry(instance) returned null".into()));
            }
            sys::rtcSetGeometryInstancedScene(geom, child.raw);
            sys::rtcSetGeometryTimeStepCount(geom, 1);
            sys::rtcSetGeometryTransform(
                geom,
                0,
                sys::RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR,
                object_to_world.as_ptr() as *const c_void,
            );
            sys::rtcCommitGeometry(geom);
            let id = sys::rtcAttachGeometry(self.raw, geom);
            sys::rtcReleaseGeometry(geom);
            inner.check("attaching instance")?;
            self.filtered |= child.filtered;
            self.children.push(Arc::clone(child));
            Ok(id)
        }
    }

    /// Builds the BVH and returns the scene ready for ray queries.
    pub fn commit(self) -> Result<Scene<'s>> {
        let flags = if self.filtered {
            self.flags | sys::RTC_SCENE_FLAG_FILTER_FUNCTION_IN_ARGUMENTS
        } else {
            self.flags
        };
        // SAFETY: valid scene handle.
        unsafe {
            sys::rtcSetSceneFlags(self.raw, flags);
            sys::rtcCommitScene(self.raw);
        }
        self.device.inner.check("rtcCommitScene")?;
        let this = std::mem::ManuallyDrop::new(self);
        // SAFETY: moving the fields out of a ManuallyDrop that is never used again.
        let (device, children) = unsafe { (ptr::read(&this.device), ptr::read(&this.children)) };
        Ok(Scene {
            raw: this.raw,
            filtered: this.filtered,
            _device: device,
            _children: children,
            _shared: PhantomData,
        })
    }
}

/// Refuses triangles that name a vertex past the last one, before Embree sees them.
fn check_indices(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<()> {
    match triangles.iter().flatten().find(|&&i| i as usize >= n_vertices) {
        Some(bad) => Err(EmbreeError(format!(
            "vertex index {bad} out of range ({n_vertices} vertices)"
        ))),
        None => Ok(()),
    }
}

impl Drop for SceneBuilder<'_> {
    fn drop(&mut self) {
        // SAFETY: we own one reference to the scene.
        unsafe { sys::rtcReleaseScene(self.raw) };
    }
}

/// A committed Embree scene: immutable and safe to query from many threads at once. It reads
/// shared geometry borrowed for `'s`.
pub struct Scene<'s> {
    raw: sys::RTCScene,
    filtered: bool,
    _device: Device,
    _children: Vec<Arc<Scene<'s>>>,
    _shared: PhantomData<&'s ()>,
}

// SAFETY: a committed Embree scene may be traversed concurrently (Embree's documented
// contract); the shared geometry it reads is only ever read.
unsafe impl Send for Scene<'_> {}
unsafe impl Sync for Scene<'_> {}

impl Drop for Scene<'_> {
    fn drop(&mut self) {
        // SAFETY: we own one reference to the scene.
        unsafe { sys::rtcReleaseScene(self.raw) };
    }
}

/// A validity mask for packet queries (-1 = active lane, 0 = inactive), 64-byte aligned as
/// Embree requires of a 16-wide packet's data (and more than 4- and 8-wide ones need).
#[repr(C, align(64))]
struct ValidMask<const N: usize>([i32; N]);

impl<const N: usize> Default for ValidMask<N> {
    fn default() -> Self {
        ValidMask([0; N])
    }
}

impl Scene<'_> {
    /// Closest hit of one ray; fills `rayhit.ray.tfar` and `rayhit.hit`.
    #[inline]
    pub fn intersect1(&self, rayhit: &mut RTCRayHit) {
        // SAFETY: valid committed scene; rayhit is a valid, aligned struct; args may be null.
        unsafe { sys::rtcIntersect1(self.raw, rayhit, ptr::null_mut()) }
    }

    /// Any hit of one ray; returns true when the segment [tnear, tfar] is blocked.
    #[inline]
    pub fn occluded1(&self, ray: &mut RTCRay) -> bool {
        // SAFETY: as for intersect1.
        unsafe { sys::rtcOccluded1(self.raw, ray, ptr::null_mut()) };
        ray.tfar == f32::NEG_INFINITY
    }

    /// Whether any geometry (here or in an instanced scene) consults query filters.
    pub fn is_filtered(&self) -> bool {
        self.filtered
    }

    /// [`Scene::intersect1`] with `accept` shown every candidate hit on a filtered geometry.
    pub fn intersect1_filtered(&self, rayhit: &mut RTCRayHit, accept: &Accept<'_>) {
        let mut context = FilterContext::new(accept);
        let mut args = intersect_arguments(false, &mut context);
        // SAFETY: as for intersect1; `args` and the context it points to outlive the call, and
        // the trampoline reads the context as the `FilterContext` it is.
        unsafe { sys::rtcIntersect1(self.raw, rayhit, &mut args) }
    }

    /// [`Scene::occluded1`] with `accept` shown every candidate hit on a filtered geometry.
    pub fn occluded1_filtered(&self, ray: &mut RTCRay, accept: &Accept<'_>) -> bool {
        let mut context = FilterContext::new(accept);
        let mut args = occluded_arguments(false, &mut context);
        // SAFETY: as for intersect1_filtered.
        unsafe { sys::rtcOccluded1(self.raw, ray, &mut args) };
        ray.tfar == f32::NEG_INFINITY
    }

    /// The scene's world-space bounds as (lower, upper), for the tests' exactness check.
    #[cfg(test)]
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut b = sys::RTCBounds::default();
        // SAFETY: valid committed scene, b is a properly aligned RTCBounds.
        unsafe { sys::rtcGetSceneBounds(self.raw, &mut b) };
        ([b.lower_x, b.lower_y, b.lower_z], [b.upper_x, b.upper_y, b.upper_z])
    }
}

/// The ray packet widths Embree has entry points for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PacketWidth {
    /// `rtcIntersect4` / `rtcOccluded4`.
    Four,
    /// `rtcIntersect8` / `rtcOccluded8`.
    Eight,
    /// `rtcIntersect16` / `rtcOccluded16`.
    Sixteen,
}

impl PacketWidth {
    /// Rays per packet.
    pub fn lanes(self) -> usize {
        match self {
            PacketWidth::Four => 4,
            PacketWidth::Eight => 8,
            PacketWidth::Sixteen => 16,
        }
    }
}

/// A hit in Embree's terms: what a packet lane's closest-hit query found, or a candidate shown
/// to a filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawHit {
    /// Distance along the ray.
    pub t: f32,
    /// Barycentric coordinate of the triangle's second corner.
    pub u: f32,
    /// Barycentric coordinate of the third corner.
    pub v: f32,
    /// The triangle's index in its geometry.
    pub prim_id: u32,
    /// The geometry's id in its scene.
    pub geom_id: u32,
    /// The instance's id in the top-level scene, or [`INVALID_GEOMETRY_ID`].
    pub inst_id: u32,
}

/// A packet of rays with its hits and its mask of active lanes, in one of the layouts Embree's
/// packet queries take ([`Packet4`], [`Packet8`], [`Packet16`]). A lane's `id` is its index, so
/// that a filter's [`Candidate::ray`] names the lane.
pub trait Packet: Default {
    /// Rays in the packet.
    const LANES: usize;
    /// Makes lane `k` trace `ray`, or leaves it inactive for `None`.
    fn set_lane(&mut self, k: usize, ray: Option<&RTCRay>);
    /// Whether any lane is active.
    fn any_active(&self) -> bool;
    /// The closest hits of the active lanes (their hits are reset first); `accept`, when given,
    /// is shown every candidate hit on a filtered geometry.
    fn intersect(&mut self, scene: &Scene<'_>, coherent: bool, accept: Option<&Accept<'_>>);
    /// Whether each active lane's segment is blocked (read with [`Packet::blocked`]); `accept`
    /// as for [`Packet::intersect`].
    fn occlude(&mut self, scene: &Scene<'_>, coherent: bool, accept: Option<&Accept<'_>>);
    /// Lane `k`'s closest hit after [`Packet::intersect`], if it has one.
    fn hit(&self, k: usize) -> Option<RawHit>;
    /// Whether lane `k` was found blocked by [`Packet::occlude`].
    fn blocked(&self, k: usize) -> bool;
}

macro_rules! packet {
    ($name:ident, $lanes:literal, $rayhit:ident, $intersect:ident, $occluded:ident) => {
        #[doc = concat!("A ", stringify!($lanes), "-wide ray packet (`", stringify!($intersect), "`, `", stringify!($occluded), "`).")]
        #[derive(Default)]
        pub struct $name {
            valid: ValidMask<$lanes>,
            rays: sys::$rayhit,
        }

        impl Packet for $name {
            const LANES: usize = $lanes;

            #[inline]
            fn set_lane(&mut self, k: usize, ray: Option<&RTCRay>) {
                let Some(r) = ray else {
                    self.valid.0[k] = 0;
                    return;
                };
                let p = &mut self.rays.ray;
                self.valid.0[k] = -1;
                p.org_x[k] = r.org_x;
                p.org_y[k] = r.org_y;
                p.org_z[k] = r.org_z;
                p.dir_x[k] = r.dir_x;
                p.dir_y[k] = r.dir_y;
                p.dir_z[k] = r.dir_z;
                p.tnear[k] = r.tnear;
                p.tfar[k] = r.tfar;
                p.time[k] = r.time;
                p.mask[k] = r.mask;
                p.id[k] = k as u32;
                p.flags[k] = 0;
            }

            #[inline]
            fn any_active(&self) -> bool {
                self.valid.0.iter().any(|&v| v != 0)
            }

            #[inline]
            fn intersect(&mut self, scene: &Scene<'_>, coherent: bool, accept: Option<&Accept<'_>>) {
                self.rays.hit.geomID = [INVALID_GEOMETRY_ID; $lanes];
                self.rays.hit.instID[0] = [INVALID_GEOMETRY_ID; $lanes];
                let valid = self.valid.0.as_ptr();
                match accept {
                    None => {
                        let mut args = plain_intersect_arguments(coherent);
                        // SAFETY: valid committed scene; mask and packet are aligned structs of
                        // this width; `args` is fully initialised and outlives the call.
                        unsafe { sys::$intersect(valid, scene.raw, &mut self.rays, &mut args) }
                    }
                    Some(accept) => {
                        let mut context = FilterContext::new(accept);
                        let mut args = intersect_arguments(coherent, &mut context);
                        // SAFETY: as above; the context `args` points to outlives the call, and
                        // the trampoline reads it as the `FilterContext` it is.
                        unsafe { sys::$intersect(valid, scene.raw, &mut self.rays, &mut args) }
                    }
                }
            }

            #[inline]
            fn occlude(&mut self, scene: &Scene<'_>, coherent: bool, accept: Option<&Accept<'_>>) {
                let valid = self.valid.0.as_ptr();
                match accept {
                    None => {
                        let mut args = plain_occluded_arguments(coherent);
                        // SAFETY: as for `intersect`.
                        unsafe { sys::$occluded(valid, scene.raw, &mut self.rays.ray, &mut args) }
                    }
                    Some(accept) => {
                        let mut context = FilterContext::new(accept);
                        let mut args = occluded_arguments(coherent, &mut context);
                        // SAFETY: as for `intersect`.
                        unsafe { sys::$occluded(valid, scene.raw, &mut self.rays.ray, &mut args) }
                    }
                }
            }

            #[inline]
            fn hit(&self, k: usize) -> Option<RawHit> {
                let h = &self.rays.hit;
                (self.valid.0[k] != 0 && h.geomID[k] != INVALID_GEOMETRY_ID).then(|| RawHit {
                    t: self.rays.ray.tfar[k],
                    u: h.u[k],
                    v: h.v[k],
                    prim_id: h.primID[k],
                    geom_id: h.geomID[k],
                    inst_id: h.instID[0][k],
                })
            }

            #[inline]
            fn blocked(&self, k: usize) -> bool {
                self.valid.0[k] != 0 && self.rays.ray.tfar[k] == f32::NEG_INFINITY
            }
        }
    };
}

packet!(Packet4, 4, RTCRayHit4, rtcIntersect4, rtcOccluded4);
packet!(Packet8, 8, RTCRayHit8, rtcIntersect8, rtcOccluded8);
packet!(Packet16, 16, RTCRayHit16, rtcIntersect16, rtcOccluded16);

fn plain_intersect_arguments(coherent: bool) -> sys::RTCIntersectArguments {
    sys::RTCIntersectArguments {
        flags: query_flags(coherent),
        feature_mask: sys::RTC_FEATURE_FLAG_ALL,
        context: ptr::null_mut(),
        filter: None,
        intersect: None,
    }
}

fn plain_occluded_arguments(coherent: bool) -> sys::RTCOccludedArguments {
    sys::RTCOccludedArguments {
        flags: query_flags(coherent),
        feature_mask: sys::RTC_FEATURE_FLAG_ALL,
        context: ptr::null_mut(),
        filter: None,
        occluded: None,
    }
}

/// A candidate hit shown to a query's filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The ray's `id` field (its index in the caller's batch).
    pub ray: u32,
    /// The hit it would be.
    pub hit: RawHit,
}

/// A query's filter: false rejects the candidate, and traversal goes on past it.
pub type Accept<'a> = dyn Fn(&Candidate) -> bool + 'a;

/// The query context handed to Embree: its own context first, so that the pointer Embree
/// passes back to the filter is the pointer to this whole struct.
#[repr(C)]
struct FilterContext<'a, 'b> {
    base: sys::RTCRayQueryContext,
    accept: &'a Accept<'b>,
}

impl<'a, 'b> FilterContext<'a, 'b> {
    fn new(accept: &'a Accept<'b>) -> Self {
        let mut base = sys::RTCRayQueryContext::default();
        base.instID.fill(INVALID_GEOMETRY_ID);
        base.instPrimID.fill(INVALID_GEOMETRY_ID);
        FilterContext { base, accept }
    }
}

fn query_flags(coherent: bool) -> sys::RTCRayQueryFlags {
    if coherent {
        sys::RTC_RAY_QUERY_FLAG_COHERENT
    } else {
        sys::RTC_RAY_QUERY_FLAG_INCOHERENT
    }
}

fn intersect_arguments(coherent: bool, context: &mut FilterContext<'_, '_>) -> sys::RTCIntersectArguments {
    sys::RTCIntersectArguments {
        flags: query_flags(coherent),
        feature_mask: sys::RTC_FEATURE_FLAG_ALL,
        context: (context as *mut FilterContext).cast(),
        filter: Some(filter_trampoline),
        intersect: None,
    }
}

fn occluded_arguments(coherent: bool, context: &mut FilterContext<'_, '_>) -> sys::RTCOccludedArguments {
    sys::RTCOccludedArguments {
        flags: query_flags(coherent),
        feature_mask: sys::RTC_FEATURE_FLAG_ALL,
        context: (context as *mut FilterContext).cast(),
        filter: Some(filter_trampoline),
        occluded: None,
    }
}

/// Embree's filter callback: shows each valid lane's candidate to the query's `accept` and
/// clears the lanes it rejects.
unsafe extern "C" fn filter_trampoline(args: *const sys::RTCFilterFunctionNArguments) {
    // SAFETY: Embree passes valid arguments for the call; `context` is the `FilterContext` a
    // `*_filtered` query put in its arguments (only those queries install this callback). The
    // ray and hit packets are N-wide structures of arrays (rtcore_ray.h's RTCRayN_* and
    // RTCHitN_* accessors): ray tfar at 8N, id at 10N; hit u at 3N, v 4N, primID 5N, geomID
    // 6N, instID (level 0) 7N. During the callback the ray's tfar is the candidate's distance.
    unsafe {
        let args = &*args;
        let context = &*(args.context as *const FilterContext);
        let n = args.N as usize;
        let ray = args.ray as *const u32;
        let hit = args.hit as *const u32;
        let float = |p: *const u32, k: usize| f32::from_bits(*p.add(k));
        for i in 0..n {
            let valid = args.valid.add(i);
            if *valid == 0 {
                continue;
            }
            let candidate = Candidate {
                ray: *ray.add(10 * n + i),
                hit: RawHit {
                    t: float(ray, 8 * n + i),
                    u: float(hit, 3 * n + i),
                    v: float(hit, 4 * n + i),
                    prim_id: *hit.add(5 * n + i),
                    geom_id: *hit.add(6 * n + i),
                    inst_id: *hit.add(7 * n + i),
                },
            };
            if !(context.accept)(&candidate) {
                *valid = 0;
            }
        }
    }
}

/// Sets flush-to-zero and denormals-are-zero on the calling thread, as Embree recommends for
/// traversal speed (denormal ray data is far below any meaningful distance).
pub fn set_flush_denormals() {
    #[cfg(target_arch = "x86_64")]
    {
        #[allow(deprecated)]
        // SAFETY: only the FTZ (bit 15) and DAZ (bit 6) bits of this thread's MXCSR change.
        unsafe {
            use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
            _mm_setcsr(_mm_getcsr() | 0x8040);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_scene(device: &Device) -> Scene<'static> {
        let mut b = SceneBuilder::new(device, BuildQuality::Medium, SceneFlags::default()).unwrap();
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        assert_eq!(
            b.attach_triangles(&positions, &[[0, 1, 2], [0, 2, 3]], true).unwrap(),
            0
        );
        b.commit().unwrap()
    }

    fn ray(x: f32, y: f32) -> RTCRay {
        RTCRay {
            org_x: x,
            org_y: y,
            org_z: 1.0,
            dir_z: -1.0,
            tfar: f32::INFINITY,
            mask: u32::MAX,
            ..Default::default()
        }
    }

    #[test]
    fn device_is_embree_4_and_scene_bounds_are_exact() {
        let device = Device::new("").unwrap();
        assert_eq!(device.version().0, 4);
        let scene = quad_scene(&device);
        assert_eq!(scene.bounds(), ([0.0, 0.0, 0.0], [1.0, 1.0, 0.0]));
    }

    #[test]
    fn packets_of_every_width_match_single_rays() {
        let device = Device::new("").unwrap();
        let scene = quad_scene(&device);
        // Lanes alternate between hits on either triangle, misses and inactive lanes.
        let lane = |k: usize| ray(-0.5 + 0.13 * k as f32, 0.9 - 0.11 * k as f32);
        let single: Vec<(u32, u32, f32)> = (0..16)
            .map(|k| {
                let mut rh = RTCRayHit {
                    ray: lane(k),
                    hit: RTCHit {
                        geomID: INVALID_GEOMETRY_ID,
                        ..Default::default()
                    },
                };
                scene.intersect1(&mut rh);
                (rh.hit.geomID, rh.hit.primID, rh.ray.tfar)
            })
            .collect();
        assert!(single.iter().any(|h| h.0 == 0) && single.iter().any(|h| h.0 == INVALID_GEOMETRY_ID));
        fn check_width<P: Packet>(scene: &Scene<'_>, lane: impl Fn(usize) -> RTCRay, single: &[(u32, u32, f32)]) {
            for coherent in [false, true] {
                let mut packet = P::default();
                for k in 0..P::LANES {
                    packet.set_lane(k, (k % 5 != 4).then(|| lane(k)).as_ref());
                }
                packet.intersect(scene, coherent, None);
                for (k, &one) in single.iter().enumerate().take(P::LANES) {
                    let found = packet.hit(k).map(|h| (h.geom_id, h.prim_id, h.t));
                    let expected = (k % 5 != 4 && one.0 != INVALID_GEOMETRY_ID).then_some(one);
                    assert_eq!(found, expected, "width {} lane {k}", P::LANES);
                }
                // The query shortened the lanes' segments to their hits: set them again.
                for k in 0..P::LANES {
                    packet.set_lane(k, (k % 5 != 4).then(|| lane(k)).as_ref());
                }
                packet.occlude(scene, coherent, None);
                for (k, one) in single.iter().enumerate().take(P::LANES) {
                    let expected = k % 5 != 4 && one.0 != INVALID_GEOMETRY_ID;
                    assert_eq!(packet.blocked(k), expected, "occluded width {} lane {k}", P::LANES);
                }
            }
        }
        check_width::<Packet4>(&scene, lane, &single);
        check_width::<Packet8>(&scene, lane, &single);
        check_width::<Packet16>(&scene, lane, &single);
    }

    #[test]
    fn filters_see_every_candidate_and_rejected_ones_are_passed() {
        let device = Device::new("").unwrap();
        // Two quads at z = 0 and z = -1, the near one filtered, the far one not.
        let mut b = SceneBuilder::new(&device, BuildQuality::Medium, SceneFlags::default()).unwrap();
        let quad = |z: f32| [[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]];
        let corners = [[0, 1, 2], [0, 2, 3]];
        assert_eq!(b.attach_triangles(&quad(0.0), &corners, true).unwrap(), 0);
        assert_eq!(b.attach_triangles(&quad(-1.0), &corners, false).unwrap(), 1);
        let scene = b.commit().unwrap();
        assert!(scene.is_filtered());
        let seen = std::cell::RefCell::new(Vec::new());
        // Rejects triangle 0 of the near quad: rays there go on to the far quad.
        let accept = |c: &Candidate| {
            seen.borrow_mut().push(*c);
            c.hit.prim_id != 0
        };
        let hit_of = |x: f32, y: f32| {
            let mut rh = RTCRayHit {
                ray: ray(x, y),
                hit: RTCHit {
                    geomID: INVALID_GEOMETRY_ID,
                    ..Default::default()
                },
            };
            scene.intersect1_filtered(&mut rh, &accept);
            (rh.hit.geomID, (rh.ray.tfar * 1e4).round() / 1e4)
        };
        // (0.8, 0.2) lies in triangle 0 (below the diagonal), (0.2, 0.8) in triangle 1.
        assert_eq!(hit_of(0.8, 0.2), (1, 2.0));
        assert_eq!(hit_of(0.2, 0.8), (0, 1.0));
        let candidates = seen.borrow().clone();
        assert_eq!(
            candidates.len(),
            2,
            "the unfiltered quad never calls back: {candidates:?}"
        );
        assert!(candidates
            .iter()
            .all(|c| c.hit.geom_id == 0 && (c.hit.t - 1.0).abs() < 1e-5 && c.hit.inst_id == INVALID_GEOMETRY_ID));
        // Occlusion and 16-wide packets (ids index the lanes) see the same.
        let mut r = ray(0.8, 0.2);
        r.tfar = 1.5;
        assert!(!scene.occluded1_filtered(&mut r, &accept));
        let mut r = ray(0.2, 0.8);
        r.tfar = 1.5;
        assert!(scene.occluded1_filtered(&mut r, &accept));
        let lane = |k: usize| {
            let (x, y) = if k.is_multiple_of(2) { (0.8, 0.2) } else { (0.2, 0.8) };
            ray(x, y)
        };
        seen.borrow_mut().clear();
        for coherent in [false, true] {
            let mut packet = Packet16::default();
            for k in 0..16 {
                packet.set_lane(k, Some(&lane(k)));
            }
            packet.intersect(&scene, coherent, Some(&accept));
            for k in 0..16 {
                assert_eq!(
                    packet.hit(k).map(|h| h.geom_id),
                    Some(if k % 2 == 0 { 1 } else { 0 }),
                    "lane {k}"
                );
            }
        }
        assert!(seen.borrow().iter().all(|c| (c.ray % 2 == 0) == (c.hit.prim_id == 0)));
    }

    #[test]
    fn embree_errors_become_results() {
        let device = Device::new("").unwrap();
        let b = SceneBuilder::new(&device, BuildQuality::Medium, SceneFlags::default()).unwrap();
        // An instance operation on a triangle geometry is invalid: Embree reports it through the
        // error callback, and the next check turns it into an error.
        // SAFETY: valid handles; Embree rejects the call and reports an error.
        unsafe {
            let geom = sys::rtcNewGeometry(device.inner.raw, sys::RTC_GEOMETRY_TYPE_TRIANGLE);
            sys::rtcSetGeometryInstancedScene(geom, b.raw);
            sys::rtcReleaseGeometry(geom);
        }
        let err = device.inner.check("test").unwrap_err();
        assert!(err.0.starts_with("test: "), "{err}");
        assert!(device.inner.check("again").is_ok(), "errors are reported once");
        // Out-of-range indices are refused before Embree sees them.
        let mut b = SceneBuilder::new(&device, BuildQuality::Medium, SceneFlags::default()).unwrap();
        assert!(b.attach_triangles(&[[0.0; 3]; 3], &[[0, 1, 3]], false).is_err());
    }
}
