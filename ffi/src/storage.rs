//! Caller-provided storage: the checks that turn a `(pointer, length)` from C into a place where a
//! Rust value of type `T` may live, and the check that a handle was initialised.

use core::ffi::c_void;
use core::ptr::NonNull;

use crate::result::SoleguardResult;

/// A pointer that is non-null and aligned for `T`, or the error code saying which it is not.
pub(crate) fn aligned<T>(ptr: *const T) -> Result<NonNull<T>, SoleguardResult> {
    let p = NonNull::new(ptr.cast_mut()).ok_or(SoleguardResult::NullPointer)?;
    if !ptr.is_aligned() {
        return Err(SoleguardResult::Misaligned);
    }
    Ok(p)
}

/// An optional output pointer: `None` for null, an error if misaligned.
pub(crate) fn optional<T>(ptr: *mut T) -> Result<Option<NonNull<T>>, SoleguardResult> {
    if ptr.is_null() {
        Ok(None)
    } else {
        aligned(ptr.cast_const()).map(Some)
    }
}

/// Storage of `len` bytes at `ptr` that can hold a `T`: non-null, aligned, large enough.
pub(crate) fn storage_for<T>(ptr: *mut c_void, len: usize) -> Result<NonNull<T>, SoleguardResult> {
    let p = aligned(ptr.cast::<T>())?;
    if len < size_of::<T>() {
        return Err(SoleguardResult::StorageTooSmall);
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[repr(C, align(8))]
    struct Eight([u8; 24]);

    #[test]
    fn null_misaligned_and_short_storage_are_refused() {
        let mut buf = [0u64; 8];
        let base = buf.as_mut_ptr().cast::<c_void>();
        assert!(storage_for::<Eight>(base, 64).is_ok());
        assert!(storage_for::<Eight>(base, 24).is_ok());
        assert_eq!(
            storage_for::<Eight>(base, 23).err(),
            Some(SoleguardResult::StorageTooSmall)
        );
        assert_eq!(
            storage_for::<Eight>(core::ptr::null_mut(), 64).err(),
            Some(SoleguardResult::NullPointer)
        );
        let off = base.cast::<u8>().wrapping_add(4).cast::<c_void>();
        assert_eq!(
            storage_for::<Eight>(off, 60).err(),
            Some(SoleguardResult::Misaligned)
        );
        // Null is reported before size, misalignment before size.
        assert_eq!(
            storage_for::<Eight>(off, 0).err(),
            Some(SoleguardResult::Misaligned)
        );
    }
}
