using Byoc.Interop;

namespace Byoc.EditorTools
{
    /// <summary>The training result as a person reads it: the ratio to the better trivial predictor
    /// first (labels are sparse, so "always 0" is the one to beat), then the other figures.</summary>
    static class MetricsText
    {
        static string F(double v, string format)
        {
            return double.IsNaN(v) ? "-" : v.ToString(format);
        }

        public static string Describe(ByocAdapterMetrics m)
        {
            bool zeroBetter = m.ZeroMae <= m.BaselineMae;
            string verdict = m.Ratio < 1.0 ? "beats" : "does not beat";
            return "Test MAE " + F(m.TestMae, "0.0000") + " = " + F(m.Ratio, "0.00") + " of " +
                (zeroBetter ? "always predicting 0" : "always predicting the mean") + " (the adapter " + verdict + " it).\n" +
                "Predicting 0: " + F(m.ZeroMae, "0.0000") + ", the mean: " + F(m.BaselineMae, "0.0000") + ".\n" +
                "Active MAE " + F(m.ActiveMae, "0.000") + ", false activation " + F(m.FalseActivation, "0.000") +
                ", Pearson r " + F(m.MeanR, "0.00") + " (key channels " + F(m.KeyR, "0.00") + "), on " + m.TestSamples +
                " test samples after " + m.Epochs + " epochs.";
        }
    }
}
