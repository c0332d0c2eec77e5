#pragma once
/// @file
/// Averaging the gradients of a module's trainable parameters over the ranks of a data-parallel
/// job, in flat coalesced buckets (the scheme of torch's DistributedDataParallel, run after
/// backward rather than overlapped with it).
///
/// @code
/// vita::nn::distributed::gradient_reducer reducer(ctx, *model);   // 25 MiB buckets
/// loss.backward();
/// reducer.reduce();                                                // every rank now holds the mean gradient
/// optimizer.step();
/// @endcode

#include <cstddef>
#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include <vita/core/check.hpp>
#include <vita/nn/distributed/context.hpp>

namespace vita::nn::distributed {

/// Replaces the gradient of every trainable parameter by its mean over the W ranks,
/// \f[ g \leftarrow \frac{1}{W}\sum_{r=0}^{W-1} g_r , \f]
/// so that W ranks with local batches of B/W samples and a mean loss take the same step as one
/// process with the global batch B (the loss of the global batch is the mean of the local means).
///
/// Buckets: the trainable parameters in reverse registration order (backward produces the last
/// layers' gradients first, as torch's DDP assumes), cut into runs of one dtype and device of at
/// most `bucket_bytes` each (a parameter larger than that is a bucket of its own). `reduce()`
/// copies each bucket's gradients into one flat buffer, launches all the buckets' all-reduces,
/// waits for them, divides by W and copies back: one collective per bucket instead of one per
/// parameter. Flat buffers are allocated at the first `reduce()` with W > 1 (bytes_per_step()
/// bytes in all).
///
/// A parameter without a gradient on this rank (unused in its forward pass) contributes zeros
/// and receives the mean of the others, so every rank takes the same step.
///
/// Not overlapped with backward: launching a bucket from tensor hooks as soon as its gradients
/// are ready (DDP's overlap) is left out; docs/distributed.md says why and what it would gain.
///
/// @param c the job; must outlive the reducer.
/// @param m the module whose `parameters()` with `requires_grad()` are reduced; its set of
///        parameters must not change afterwards.
/// @param bucket_bytes the bucket cap, > 0; DDP's default `bucket_cap_mb = 25` (25 MiB).
class gradient_reducer
{
public:
    gradient_reducer(context& c, torch::nn::Module& m, std::size_t bucket_bytes = 25u << 20) : context_(&c)
    {
        check_arg(bucket_bytes > 0, "bucket_bytes", "is 0; expected a bucket size in bytes > 0");
        auto params = m.parameters();
        bucket* open = nullptr;
        std::size_t open_bytes = 0;
        for (auto it = params.rbegin(); it != params.rend(); ++it) {
            if (!it->requires_grad())
                continue;
            const std::size_t bytes = static_cast<std::size_t>(it->numel()) * it->element_size();
            const bool fits = open != nullptr && open->params.front().scalar_type() == it->scalar_type() &&
                              open->params.front().device() == it->device() && open_bytes + bytes <= bucket_bytes;
            if (!fits) {
                buckets_.emplace_back();
                open = &buckets_.back();
                open_bytes = 0;
            }
            open->params.push_back(*it);
            open->offsets.push_back(open->numel);
            open->numel += it->numel();
            open_bytes += bytes;
            bytes_ += bytes;
        }
    }

    /// Averages the gradients over the ranks, in place; call after `backward()` on every rank.
    /// A no-op for a job of one process. @throws peer_error as the context's collectives.
    void reduce()
    {
        if (context_->world_size() == 1 || buckets_.empty())
            return;
        torch::NoGradGuard no_grad;
        for (auto& b : buckets_)
            gather(b);
        context_->run_all_reduce([this](const auto& all_reduce_sum, auto& works) {
            for (auto& b : buckets_)
                works.push_back(all_reduce_sum(b.flat));
        });
        for (auto& b : buckets_)
            scatter(b);
    }

    /// The number of buckets, i.e. of all-reduce calls per step.
    std::size_t bucket_count() const { return buckets_.size(); }
    /// The bytes all-reduced per step: the size of every trainable parameter's gradient.
    std::size_t bytes_per_step() const { return bytes_; }

private:
    struct bucket
    {
        std::vector<torch::Tensor> params;
        std::vector<std::int64_t> offsets;  ///< of each parameter in the flat buffer, in elements
        std::int64_t numel = 0;
        std::vector<at::Tensor> flat;       ///< one flat buffer (c10d takes a vector of tensors)
    };

    void gather(bucket& b) const
    {
        if (b.flat.empty()) {
            const auto& p = b.params.front();
            b.flat.push_back(torch::empty({b.numel}, p.options().device(context_->device())));
        }
        for (std::size_t i = 0; i < b.params.size(); ++i) {
            auto slice = b.flat[0].narrow(0, b.offsets[i], b.params[i].numel());
            const auto& g = b.params[i].grad();
            if (g.defined())
                slice.copy_(g.reshape({-1}));
            else
                slice.zero_();
        }
    }

    void scatter(bucket& b) const
    {
        b.flat[0].div_(static_cast<double>(context_->world_size()));
        for (std::size_t i = 0; i < b.params.size(); ++i) {
            auto& p = b.params[i];
            const auto mean = b.flat[0].narrow(0, b.offsets[i], p.numel()).view(p.sizes());
            if (p.grad().defined())
                p.mutable_grad().copy_(mean);
            else
                p.mutable_grad() = mean.to(p.device()).clone();
        }
    }

    context* context_;
    std::vector<bucket> buckets_;
    std::size_t bytes_ = 0;
};

}  // namespace vita::nn::distributed
