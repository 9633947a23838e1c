//! `uniform_block!`: a `#[repr(C)]` uniform struct declared with its field table, which the
//! naga test compares with the WGSL struct (the ray cast's, the queries', the light passes').

/// Declares a `#[repr(C)]` uniform struct and its [`FIELDS`](crate::passes::raycast::RaycastUniforms::FIELDS) table
/// (name and byte offset of each field), which a test compares with the WGSL struct through
/// naga's layouter.
macro_rules! uniform_block {
    (
        $(#[$meta:meta])* pub struct $name:ident {
            $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        impl $name {
            /// Each field's name and byte offset, in declaration order.
            pub const FIELDS: &[(&str, usize)] =
                &[$((stringify!($field), std::mem::offset_of!($name, $field)),)*];
        }
    };
}
pub(crate) use uniform_block;
