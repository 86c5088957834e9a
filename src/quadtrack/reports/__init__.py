"""What people read: terminal tables, figures, HTML and Markdown reports."""
