//! The timestamp queries that time a frame's compute pass on the GPU, where
//! the adapter has them.
//!
//! How it works: [`Timestamps::new`] makes a query set of two timestamps, a
//! buffer they are resolved into and a mappable copy of it. A timed pass writes
//! the first timestamp at its beginning and the second at its end
//! ([`Timestamps::pass_writes`]); after the pass the encoder resolves them and
//! copies them to the mappable buffer ([`Timestamps::resolve`]); once the frame
//! is done, [`Timestamps::read`] turns the difference of the two ticks into a
//! duration with the queue's timestamp period.

use super::resources::read_buffer;
use super::{GpuContext, GpuError};
use std::time::Duration;

/// The two queries of one timed pass, and the buffers they are read through.
pub(super) struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

impl Timestamps {
    /// The queries and buffers, where `ctx` has timestamp queries (None elsewhere).
    pub(super) fn new(ctx: &GpuContext) -> Option<Self> {
        let device = &ctx.device;
        ctx.has_timestamps().then(|| Timestamps {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp readback"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            period_ns: ctx.queue.get_timestamp_period() as f64,
        })
    }

    /// The timestamp writes of a timed pass: one at its beginning, one at its end.
    pub(super) fn pass_writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    /// Records, after the timed pass, the resolve of the two queries and their
    /// copy to the mappable buffer.
    pub(super) fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.queries, 0..2, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16);
    }

    /// The time between the two timestamps of the last timed pass (call once its
    /// submission has completed).
    pub(super) fn read(&self, ctx: &GpuContext) -> Result<Duration, GpuError> {
        let bytes = read_buffer(ctx, &self.readback, 16)?;
        let ticks: [u64; 2] = bytemuck::pod_read_unaligned(&bytes);
        Ok(Duration::from_nanos((ticks[1].saturating_sub(ticks[0]) as f64 * self.period_ns) as u64))
    }
}
