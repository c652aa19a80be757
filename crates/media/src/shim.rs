//! Loading the embedded shim: written to an anonymous in-memory file (`memfd_create`) and
//! `dlopen`ed from there, once per process, so one `mimesis` binary carries it and `cargo
//! install` needs nothing beside it.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::io::Write;
use std::os::fd::{AsRawFd, FromRawFd};
use std::sync::OnceLock;

use crate::MediaError;

static SHIM: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/libmimesis_media.so"));
/// The ABI `shim/media.cpp` implements.
const ABI_VERSION: c_int = 1;
const ERR_LEN: usize = 512;

/// A C message buffer the shim fills on failure.
pub(crate) struct ErrBuf([c_char; ERR_LEN]);

impl ErrBuf {
    pub(crate) fn new() -> ErrBuf {
        ErrBuf([0; ERR_LEN])
    }
    pub(crate) fn ptr(&mut self) -> *mut c_char {
        self.0.as_mut_ptr()
    }
    pub(crate) fn message(&self) -> String {
        let s = unsafe { CStr::from_ptr(self.0.as_ptr()) }.to_string_lossy().into_owned();
        if s.is_empty() {
            "OpenCV gave no reason".into()
        } else {
            s
        }
    }
}

type CaptureOpenFn = unsafe extern "C" fn(*const c_char, *mut c_char) -> *mut c_void;
type CapturePropsFn =
    unsafe extern "C" fn(*mut c_void, *mut f64, *mut f64, *mut f64, *mut f64, *mut c_char) -> c_int;
type CaptureReadFn = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut c_char) -> c_int;
type CaptureCloseFn = unsafe extern "C" fn(*mut c_void);
type WriterOpenFn = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    f64,
    c_int,
    c_int,
    c_int,
    c_int,
    *mut c_char,
) -> *mut c_void;
type WriterWriteFn = unsafe extern "C" fn(*mut c_void, *const c_void, *mut c_char) -> c_int;
type WriterCloseFn = unsafe extern "C" fn(*mut c_void, *mut c_char) -> c_int;
type ImreadFn = unsafe extern "C" fn(*const c_char, c_int, *mut c_void, *mut c_char) -> c_int;
type ImwriteFn = unsafe extern "C" fn(*const c_char, *const c_void, *mut c_char) -> c_int;
type ImencodeFn = unsafe extern "C" fn(
    *const c_char,
    *const c_void,
    *const c_int,
    c_int,
    *mut *mut u8,
    *mut usize,
    *mut c_char,
) -> c_int;
type FreeFn = unsafe extern "C" fn(*mut u8);
type ImdecodeFn = unsafe extern "C" fn(*const u8, usize, c_int, *mut c_void, *mut c_char) -> c_int;

/// The shim's functions (signatures as in `shim/media.cpp`).
pub(crate) struct Api {
    pub capture_open: CaptureOpenFn,
    pub capture_props: CapturePropsFn,
    pub capture_read: CaptureReadFn,
    pub capture_close: CaptureCloseFn,
    pub writer_open: WriterOpenFn,
    pub writer_write: WriterWriteFn,
    pub writer_close: WriterCloseFn,
    pub imread: ImreadFn,
    pub imwrite: ImwriteFn,
    pub imencode: ImencodeFn,
    pub free: FreeFn,
    pub imdecode: ImdecodeFn,
}

/// The loaded shim, loading it on the first call.
pub(crate) fn api() -> Result<&'static Api, MediaError> {
    static API: OnceLock<Result<Api, String>> = OnceLock::new();
    API.get_or_init(load).as_ref().map_err(|e| MediaError::Load(e.clone()))
}

fn dl_error() -> String {
    let e = unsafe { libc::dlerror() };
    if e.is_null() {
        "unknown dlopen error".into()
    } else {
        unsafe { CStr::from_ptr(e) }.to_string_lossy().into_owned()
    }
}

fn load() -> Result<Api, String> {
    let fd = unsafe { libc::memfd_create(c"mimesis-media".as_ptr(), libc::MFD_CLOEXEC) };
    if fd < 0 {
        return Err(format!("memfd_create: {}", std::io::Error::last_os_error()));
    }
    let mut file = unsafe { std::fs::File::from_raw_fd(fd) };
    file.write_all(SHIM).map_err(|e| format!("writing the shim to memory: {e}"))?;
    let path = format!("/proc/self/fd/{}\0", file.as_raw_fd());
    let handle = unsafe { libc::dlopen(path.as_ptr().cast(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    // The mapping outlives the descriptor: `file` may close now.
    drop(file);
    if handle.is_null() {
        return Err(dl_error());
    }
    let sym = |name: &CStr| -> Result<*mut c_void, String> {
        let p = unsafe { libc::dlsym(handle, name.as_ptr()) };
        if p.is_null() {
            Err(format!("the shim lacks {}", name.to_string_lossy()))
        } else {
            Ok(p)
        }
    };
    macro_rules! f {
        ($name:literal, $ty:ty) => {
            // SAFETY: the symbol is the shim's function of that name, whose C signature is
            // `$ty` (the ABI version below checks the shim is the one built with this code).
            unsafe { std::mem::transmute::<*mut c_void, $ty>(sym($name)?) }
        };
    }
    let abi = f!(c"mm_abi_version", unsafe extern "C" fn() -> c_int);
    let version = unsafe { abi() };
    if version != ABI_VERSION {
        return Err(format!("the shim speaks ABI {version}, this build expects {ABI_VERSION}"));
    }
    Ok(Api {
        capture_open: f!(c"mm_capture_open", CaptureOpenFn),
        capture_props: f!(c"mm_capture_props", CapturePropsFn),
        capture_read: f!(c"mm_capture_read", CaptureReadFn),
        capture_close: f!(c"mm_capture_close", CaptureCloseFn),
        writer_open: f!(c"mm_writer_open", WriterOpenFn),
        writer_write: f!(c"mm_writer_write", WriterWriteFn),
        writer_close: f!(c"mm_writer_close", WriterCloseFn),
        imread: f!(c"mm_imread", ImreadFn),
        imwrite: f!(c"mm_imwrite", ImwriteFn),
        imencode: f!(c"mm_imencode", ImencodeFn),
        free: f!(c"mm_free", FreeFn),
        imdecode: f!(c"mm_imdecode", ImdecodeFn),
    })
}
