//! The opaque pointers handed to a master (instances and saved FMU states) and the guard around
//! every call on them; shared by both standards' functions.
//!
//! A handle is a `Box` whose first field is a magic number: a pointer whose first word is not
//! the type's magic (another FMU's, a freed one) is refused instead of used.

use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A type handed out as an opaque pointer, `#[repr(C)]` with its magic number first.
pub trait Handle: Sized {
    /// The magic number of this type.
    const MAGIC: u64;
    /// The magic field (cleared when the handle is freed).
    fn magic_mut(&mut self) -> &mut u64;
}

/// The message of a caught panic.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The object behind `p`, if `p` is non-NULL and carries `T`'s magic.
///
/// # Safety
/// A non-NULL `p` points to at least 8 readable bytes (a handle of some FMU, possibly freed
/// but still mapped, which the magic check then catches).
pub unsafe fn recover<'a, T: Handle>(p: *mut c_void) -> Option<&'a mut T> {
    if p.is_null() {
        return None;
    }
    // SAFETY: as the caller guarantees; the magic is the first field of every handle.
    if unsafe { *(p as *const u64) } != T::MAGIC {
        None
    } else {
        Some(unsafe { &mut *(p as *mut T) })
    }
}

/// Store `v` at `*slot`: into the handle already there if it is a `T`, else in a new box.
///
/// # Safety
/// `slot` is a valid pointer to a pointer (NULL or a handle).
pub unsafe fn store<T: Handle>(slot: *mut *mut c_void, v: T) {
    unsafe {
        match recover::<T>(*slot) {
            Some(existing) => *existing = v,
            None => *slot = Box::into_raw(Box::new(v)) as *mut c_void,
        }
    }
}

/// Free the handle at `*slot` and set `*slot` to NULL; true also when there is nothing to
/// free (`slot` or `*slot` NULL), false when `*slot` is not a `T`.
///
/// # Safety
/// `slot` is NULL or a valid pointer to a pointer (NULL or a handle).
pub unsafe fn release<T: Handle>(slot: *mut *mut c_void) -> bool {
    unsafe {
        if slot.is_null() || (*slot).is_null() {
            return true;
        }
        let Some(h) = recover::<T>(*slot) else {
            return false;
        };
        *h.magic_mut() = 0;
        drop(Box::from_raw(h as *mut T));
        *slot = std::ptr::null_mut();
        true
    }
}

/// Free the instance `c` (ignored when NULL or foreign); the magic is cleared first, so that a
/// second free of the same pointer is caught while the memory is still mapped.
///
/// # Safety
/// `c` is NULL or a handle; it is not used afterwards.
pub unsafe fn free<T: Handle>(c: *mut c_void) {
    let mut slot = c;
    let _ = catch_unwind(AssertUnwindSafe(|| unsafe { release::<T>(&mut slot) }));
}

/// Run `f` on the instance behind `c`: `refused` for a NULL or foreign pointer (nothing can be
/// logged without an instance), `on_panic(instance, message)` when `f` panics (never an unwind
/// across the C boundary).
///
/// # Safety
/// `c` is NULL or a handle not freed.
pub unsafe fn guard<T: Handle, S>(
    c: *mut c_void,
    refused: S,
    f: impl FnOnce(&mut T) -> S,
    on_panic: impl FnOnce(&mut T, String) -> S,
) -> S {
    let Some(inst) = (unsafe { recover::<T>(c) }) else {
        return refused;
    };
    let p = inst as *mut T;
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *p }))) {
        Ok(s) => s,
        // SAFETY: the closure's borrow ended with the unwind.
        Err(payload) => on_panic(unsafe { &mut *p }, panic_text(payload.as_ref())),
    }
}

/// Copy a serialized state into the master's buffer of `size` bytes.
///
/// # Safety
/// A non-NULL `buf` points to `size` writable bytes.
pub unsafe fn copy_serialized(bytes: &[u8], buf: *mut u8, size: usize, size_function: &str) -> Result<(), String> {
    if bytes.len() != size {
        return Err(format!("size = {size}, but {size_function} is {}", bytes.len()));
    }
    let Some(out) = (unsafe { crate::api::slice_mut(buf, size) }) else {
        return Err("serializedState is NULL".into());
    };
    out.copy_from_slice(bytes);
    Ok(())
}
