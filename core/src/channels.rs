//! Images of several channels on one grid (a microscope's fluorescence channels, a vector
//! field's components): one scalar [`Volume`] per channel, all of the same dimensions,
//! spacing and placement. Readers that find a channel axis return every channel
//! ([`crate::io::load_channels`]); a file without one is a one-channel image.

use crate::volume::Volume;
use crate::voxel::VoxelData;

/// The most channels an image may have: more is a file whose "channel" axis is something
/// else (time, a stack of slices) and is refused rather than split into hundreds of volumes.
pub const MAX_CHANNELS: usize = 16;

/// Why channels do not form one image.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ChannelsError {
    /// No channel at all.
    #[error("an image needs at least one channel")]
    Empty,
    /// More than [`MAX_CHANNELS`].
    #[error("{0} channels: at most {MAX_CHANNELS} are read")]
    TooMany(usize),
    /// A channel's grid differs from the first's.
    #[error("channel {0} has another grid (dimensions, spacing or placement) than channel 0")]
    Grid(usize),
}

/// One or more channels on one grid.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiVolume {
    channels: Vec<Volume>,
}

impl MultiVolume {
    /// Channels on one grid, 1 to [`MAX_CHANNELS`] of them.
    pub fn new(channels: Vec<Volume>) -> Result<Self, ChannelsError> {
        let Some(first) = channels.first() else {
            return Err(ChannelsError::Empty);
        };
        if channels.len() > MAX_CHANNELS {
            return Err(ChannelsError::TooMany(channels.len()));
        }
        if let Some(k) = channels.iter().position(|c| {
            c.dims() != first.dims()
                || c.spacing().map(f64::to_bits) != first.spacing().map(f64::to_bits)
                || c.orientation() != first.orientation()
        }) {
            return Err(ChannelsError::Grid(k));
        }
        Ok(Self { channels })
    }

    /// A one-channel image.
    pub fn single(volume: Volume) -> Self {
        Self {
            channels: vec![volume],
        }
    }

    /// The channels, in the file's order.
    pub fn channels(&self) -> &[Volume] {
        &self.channels
    }

    /// How many channels (at least 1).
    pub fn len(&self) -> usize {
        self.channels.len()
    }

    /// Always false: an image has at least one channel.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The channels, owned.
    pub fn into_channels(self) -> Vec<Volume> {
        self.channels
    }

    /// Channel 0, owned (what a one-volume reader returns for a multi-channel file).
    pub fn into_first(self) -> Volume {
        self.channels
            .into_iter()
            .next()
            .expect("an image has at least one channel")
    }
}

/// How the channels of `data` are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelLayout {
    /// Channel fastest: c0 c1 … of voxel 0, then of voxel 1 (NRRD's leading component axis,
    /// MetaImage's `ElementNumberOfChannels`).
    Interleaved,
    /// Channel slowest: every voxel of channel 0, then of channel 1 (NIfTI's 4th axis,
    /// OME-Zarr's `c` before the spatial axes).
    Planar,
}

/// `data` of `voxels × channels` values split into one buffer per channel.
pub fn split(
    data: VoxelData,
    voxels: usize,
    channels: usize,
    layout: ChannelLayout,
) -> Vec<VoxelData> {
    debug_assert_eq!(data.len(), voxels * channels);
    if channels == 1 {
        return vec![data];
    }
    match data {
        VoxelData::U8(v) => split_typed(&v, voxels, channels, layout)
            .into_iter()
            .map(VoxelData::U8)
            .collect(),
        VoxelData::U16(v) => split_typed(&v, voxels, channels, layout)
            .into_iter()
            .map(VoxelData::U16)
            .collect(),
        VoxelData::I16(v) => split_typed(&v, voxels, channels, layout)
            .into_iter()
            .map(VoxelData::I16)
            .collect(),
        VoxelData::F32(v) => split_typed(&v, voxels, channels, layout)
            .into_iter()
            .map(VoxelData::F32)
            .collect(),
    }
}

/// `v` of `voxels × channels` values laid out as `layout`, one vector per channel.
fn split_typed<T: Copy>(
    v: &[T],
    voxels: usize,
    channels: usize,
    layout: ChannelLayout,
) -> Vec<Vec<T>> {
    match layout {
        ChannelLayout::Planar => v.chunks_exact(voxels).map(<[T]>::to_vec).collect(),
        ChannelLayout::Interleaved => (0..channels)
            .map(|c| v.iter().skip(c).step_by(channels).copied().collect())
            .collect(),
    }
}

/// The channels of `data` as volumes named `name` on one grid of `dims`, `spacing` and
/// `orientation`.
pub fn volumes(
    name: &str,
    dims: [usize; 3],
    spacing: [f64; 3],
    orientation: Option<crate::Orientation>,
    data: Vec<VoxelData>,
) -> Result<MultiVolume, crate::volume::VolumeError> {
    let channels = data
        .into_iter()
        .map(|d| {
            let v = Volume::new(name, dims, spacing, d)?;
            Ok(match orientation {
                Some(o) => v.with_orientation(o),
                None => v,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MultiVolume::new(channels).expect("one grid, at most MAX_CHANNELS"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_and_planar_data_split_into_their_channels() {
        let interleaved = VoxelData::U16(vec![1, 10, 2, 20, 3, 30]);
        assert_eq!(
            split(interleaved, 3, 2, ChannelLayout::Interleaved),
            vec![
                VoxelData::U16(vec![1, 2, 3]),
                VoxelData::U16(vec![10, 20, 30])
            ]
        );
        let planar = VoxelData::F32(vec![1.0, 2.0, 3.0, 10.0, 20.0, 30.0]);
        assert_eq!(
            split(planar, 3, 2, ChannelLayout::Planar),
            vec![
                VoxelData::F32(vec![1.0, 2.0, 3.0]),
                VoxelData::F32(vec![10.0, 20.0, 30.0])
            ]
        );
    }

    #[test]
    fn channels_share_one_grid() {
        let a = Volume::new("a", [2, 1, 1], [1.0; 3], VoxelData::U8(vec![1, 2])).unwrap();
        let b = Volume::new("b", [1, 2, 1], [1.0; 3], VoxelData::U8(vec![1, 2])).unwrap();
        assert_eq!(
            MultiVolume::new(vec![a.clone(), b]),
            Err(ChannelsError::Grid(1))
        );
        assert_eq!(MultiVolume::new(vec![]), Err(ChannelsError::Empty));
        let many = vec![a.clone(); MAX_CHANNELS + 1];
        assert_eq!(
            MultiVolume::new(many),
            Err(ChannelsError::TooMany(MAX_CHANNELS + 1))
        );
        assert_eq!(MultiVolume::new(vec![a.clone(), a]).unwrap().len(), 2);
    }
}
